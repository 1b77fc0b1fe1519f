#pragma once
// A scene as written in a scene file (config/scenes/*.yaml), parsed and validated once. The file
// format is documented in tools/sim/FORMATS.md; every field here has its default in code and the
// file only overrides it.
//
// World frame: x, y on the floor plan, z up with the floor at z = 0, metres; yaw
// counter-clockwise from +x.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "motl/sim/geometry.hpp"
#include "motl/sim/object_class.hpp"

namespace motl::sim {

// A bad scene file: what() is "FILE:LINE:COLUMN: KEY.PATH: message".
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

enum class StaticKind { kWall, kPillar, kBox, kTable, kBench, kChair, kBin, kPlant };

struct StaticSpec {
  StaticKind kind = StaticKind::kBox;
  std::string name;          // optional; benches and chairs are referred to by it
  Xy at;                     // centre (walls: start point)
  Xy to;                     // walls only: end point
  double yaw_rad = 0.0;      // boxes, tables: local x axis; benches, chairs: the sitter's facing
  double length_m = 1.0;     // boxes, tables: along local x; benches, chairs: along the seat row
  double width_m = 0.5;      // boxes, tables: along local y; benches, chairs: seat depth
  double height_m = 1.0;
  double radius_m = 0.3;     // pillars, bins, plants
  double thickness_m = 0.2;  // walls
  int seats = 0;             // benches: number of seats (0 = length / 0.6 m)
  double reflectivity = 50.0;
  ObjectClass object_class = ObjectClass::kFurniture;  // boxes may override
};

// Unset fields (NaN) are drawn from the seed.
struct BodySpec {
  double height_m = -1.0;
  double width_scale = -1.0;
  double top_reflectivity = -1.0;
  double bottom_reflectivity = -1.0;
  double skin_reflectivity = -1.0;
};

struct PlanStep {
  enum class Kind { kWalk, kStand, kSit, kLeave };
  Kind kind = Kind::kWalk;
  std::vector<Xy> waypoints;  // walk
  double duration_s = 0.0;    // stand, sit
  std::string seat;           // sit: "NAME" (first free seat) or "NAME/INDEX"
};

// One person, or a group walking side by side (members > 1) behind the first member.
struct PersonSpec {
  std::string name;
  int members = 1;
  double spacing_m = 0.7;
  double start_s = 0.0;
  Xy start;
  double speed_mps = 1.3;
  bool repeat = false;        // run the plan again and again (after a final walk back, if any)
  std::vector<PlanStep> plan;
  BodySpec body;
};

// People generated from the seed: some present at the start, more arriving over time.
struct CrowdSpec {
  int initial = 0;
  double arrivals_per_min = 0.0;
  int max_present = 25;
  std::vector<Xy> entrances;     // where arrivals appear and everyone finally leaves
  std::vector<Xy> destinations;  // places people walk to (jittered by `jitter_m`)
  double jitter_m = 1.0;
  Range visits{1, 4};
  double stand_probability = 0.35;
  double sit_probability = 0.3;
  Range stand_s{5, 40};
  Range sit_s{20, 90};
  Range speed_mps{1.0, 1.5};
  double group_probability = 0.2;  // a group has 2 or 3 members
};

struct MoverSpec {
  ObjectClass object_class = ObjectClass::kTrolley;  // kTrolley or kCleaningMachine
  std::string name;
  std::vector<Xy> path;
  double speed_mps = 1.2;
  double turn_rate_rad_s = 1.5;
  bool loop = true;
  double start_s = 0.0;
  bool pusher = true;  // trolleys: a person walks behind, pushing it
  double reflectivity = 60.0;
};

struct RobotSpec {
  std::vector<Xy> path;  // at least one point; the robot stays put when there is only one
  double speed_mps = 0.5;
  double turn_rate_rad_s = 0.5;
  bool loop = true;
  double start_yaw_rad = 0.0;
};

// Sensor pose on the robot base (base_link: x forward, y left, z up, on the floor).
struct MountPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.8;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct Vlp16Spec {
  MountPose mount;
  double rpm = 600.0;
  bool dual_return = false;
  double range_noise_m = 0.03;       // Gaussian sigma
  double dropout_probability = 0.005;  // per return, grows to +0.1 at max range on dark targets
  double max_range_m = 100.0;
  double min_range_m = 0.4;
  double reflectivity_noise = 2.0;   // Gaussian sigma, reflectivity units
  double start_azimuth_deg = 0.0;
};

// The Hokuyo UTM-30LX 2D LiDAR (scan plane horizontal unless the mount tilts it).
//
// Default mount: at the robot's front (x 0.25 m, ahead of the VLP-16 mast, so that nothing on
// the robot is in its 270° view) and low, z 0.30 m: below the knee of every body the simulator
// builds (knee height ≈ 0.285 H ≥ 0.43 m for H ≥ 1.5 m), so the plane cuts the shins, two
// separate ~0.1 m arcs 7 cm apart even when a person stands still; and below bench and chair
// seats (0.45 m), so that sitters show their shins and the furniture its legs, the leg detector's
// hard negatives.
struct HokuyoSpec {
  bool enabled = true;
  MountPose mount{0.25, 0.0, 0.30, 0.0, 0.0, 0.0};
  // Gaussian sigma of a range up to 10 m, growing linearly to 3x at 30 m (UTM-30LX: σ < 10 mm
  // within 10 m, σ < 30 mm to 30 m).
  double range_noise_m = 0.01;
  double dropout_probability = 0.002;  // per step, plus up to 0.1 for dark targets at max range
  double intensity_noise = 40.0;       // Gaussian sigma, in the sensor's intensity units
  double max_range_m = 30.0;           // rated range; farther targets give "no object in range"
  double uptime_s = -1.0;              // sensor clock at sim time 0; < 0: drawn from the seed
  double clock_drift_ppm = 0.0;        // the sensor's crystal against the sim clock
  // From the last step to the host's read of the whole reply: a ~6.7 kB ME reply over USB full
  // speed (12 Mbit/s) takes ~5 ms; the host's USB polling adds a half-normal jitter.
  double transport_delay_ms = 5.0;
  double transport_jitter_ms = 0.5;    // sigma
};

// The ASUS Xtion PRO LIVE depth camera (PrimeSense PS1080): 640×480 depth at 30 fps, usable from
// 0.8 to 3.5 m, FOV as the PS1080 reports it (58.27° × 45.38°).
//
// Default mount: level (pitch 0) at the robot's front, x 0.20 m, z 1.59 m. With a level camera the
// view at distance d spans z ± d·tan(22.69°), and a person 0.9 m away (the near end of the use
// range) shows the head top of the tallest simulated body (1.95 m, 21.8° above the axis) and the
// shoulder line of the shortest (0.818 · 1.5 m = 1.23 m, 21.8° below): z 1.59 m leaves the same
// 0.9° (9 px) margin at both image edges; farther away both stay in view up to 3.5 m (and the
// head and shoulders of sitters from ~1.5 m). Lower mounts lose tall heads at 0.9 m, higher ones
// the short people's shoulders. The camera is 0.10 m ahead of the VLP-16 (x 0.10 m) and 0.74 m
// above it, so the VLP-16 is behind it, outside its view (the simulator has no robot geometry,
// so nothing of the robot occludes any sensor).
//
// Depth noise grows with z² as structured-light depth does (the disparity error propagated to
// depth; Khoshelham and Elberink, "Accuracy and Resolution of Kinect Depth Data", Sensors 2012,
// measure ~4 cm at 5 m): σ_z = depth_noise_per_m · z², a commonly quoted fit, quantised to mm. Holes: a pixel whose depth
// differs from a 4-neighbour's by more than edge_threshold_m is dropped with
// edge_hole_probability (the projector's shadow and the correlation window failing at silhouette
// edges).
// Off unless the scene or `motl sim --xtion` turns it on: 30 depth frames a second cost more to
// render and store than the other sensors together.
struct XtionSpec {
  bool enabled = false;
  MountPose mount{0.20, 0.0, 1.59, 0.0, 0.0, 0.0};
  int width = 640;
  int height = 480;
  int fps = 30;
  double hfov_rad = 1.017074704;  // as a real PS1080 reports them (OpenNI2 PS1080 driver)
  double vfov_rad = 0.791989565;
  double min_range_m = 0.8;       // depth (optical z) outside [min, max]: 0 = no data
  double max_range_m = 3.5;
  double depth_noise_per_m = 1.425e-3;  // σ_z (m) = this · z² (z in m): 5.7 mm at 2 m
  double edge_threshold_m = 0.10;
  double edge_hole_probability = 0.5;
  // Rays are cast on a grid every ray_step pixels; a k×k block whose four corners and centre see
  // one plane of the same part of the same object is filled by interpolating 1/z (exact on
  // planes), every other block is cast pixel by pixel, so silhouettes stay sharp. 1 casts every
  // pixel (17–45 ms a frame on one core); 4 casts 13–25 % of the rays (3–6 ms a frame in the
  // shipped scenes). Objects thinner than ray_step pixels can fall between the rays of a block.
  int ray_step = 4;
  double uptime_s = -1.0;          // device clock at sim time 0; < 0: drawn from the seed
  double clock_drift_ppm = 0.0;    // the camera's crystal against the sim clock
  // From the exposure to the host holding the whole frame: readout, the PS1080's depth
  // computation and the USB 2.0 transfer of ~600 kB (plausible, not a measurement), plus a
  // half-normal jitter.
  double transport_delay_ms = 25.0;
  double transport_jitter_ms = 2.0;  // sigma
};

struct Scene {
  std::string name;
  double floor_reflectivity = 30.0;
  std::optional<double> ceiling_z_m;
  double ceiling_reflectivity = 40.0;
  double latitude_deg = 53.2284;   // for the $GPRMC sentence
  double longitude_deg = -0.5488;
  std::vector<StaticSpec> statics;
  std::vector<PersonSpec> people;
  CrowdSpec crowd;
  std::vector<MoverSpec> movers;
  RobotSpec robot;
  Vlp16Spec vlp16;
  HokuyoSpec hokuyo;
  XtionSpec xtion;
};

// Parses a scene. `source_name` is used in error messages. Throws SceneError.
Scene parse_scene(const std::string& text, const std::string& source_name);
// Reads and parses a file. Throws SceneError (also when the file cannot be read).
Scene load_scene_file(const std::string& path);

}  // namespace motl::sim
