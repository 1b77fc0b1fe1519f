#pragma once
// The simulated world, independent of any sensor model: static geometry, people, non-human movers
// and the robot, each a pure function of time. Sensor models (VLP-16 now, UTM-30LX and Xtion
// later) cast rays through a RayCaster and read the robot's path for odometry.
//
// Time is seconds since the start of the simulation (double); the renderer converts its integer
// nanosecond firing times. A World is immutable once built and may be shared between threads;
// a RayCaster is owned by one thread.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "motl/sim/body_model.hpp"
#include "motl/sim/geometry.hpp"
#include "motl/sim/object_class.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/timeline.hpp"

namespace motl::sim {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// world_from_sensor: p_world = rotation * p_sensor + translation.
struct Pose3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 translation = Vec3::Zero();
};

Pose3 mounted_pose(const Pose2& base, const MountPose& mount);

struct ObjectInfo {
  std::uint32_t id = kNoObject;
  ObjectClass object_class = ObjectClass::kNone;
  std::string name;  // scene name, or "person_<id>", "trolley_<id>", ...
};

struct Seat {
  Xy position;      // where the pelvis is, projected on the floor
  double yaw_rad = 0.0;  // the sitter's facing
  double height_m = 0.45;
  std::uint32_t object_id = kNoObject;
  std::string owner;     // scene name of the bench or chair
};

// A solid with one identity: a static object, or a dynamic one posed at some time.
struct Body {
  std::uint32_t id = kNoObject;
  ObjectClass object_class = ObjectClass::kNone;
  std::vector<Primitive> primitives;
  Aabb bounds;
};

struct PersonTrack {
  std::uint32_t id = kNoObject;
  BodyParams body;
  Timeline timeline;
  int group = -1;           // people with the same group walk together
  // Followers take their placement from a leader (group members) or a mover (trolley pushers).
  enum class Follow : std::uint8_t { kNone, kPerson, kMover } follow = Follow::kNone;
  int follow_index = -1;
  Xy follow_offset;         // in the leader's frame
  int member_index = 0;     // group members sit on the seats next to the leader's
};

struct MoverTrack {
  std::uint32_t id = kNoObject;
  ObjectClass object_class = ObjectClass::kTrolley;
  Timeline timeline;
  std::vector<Primitive> local;  // own frame
  Aabb local_bounds;
};

// A thing's full-body box: centre, size along its own axes, yaw about z (world frame).
struct OrientedBox {
  Vec3 centre = Vec3::Zero();
  Vec3 size = Vec3::Zero();
  double yaw_rad = 0.0;
};

class World {
 public:
  // Builds the world; people are generated from `seed` up to `horizon_s` seconds. Throws
  // SceneError for plans that cannot be carried out (e.g. a seat name that does not exist).
  World(const Scene& scene, std::uint64_t seed, double horizon_s);

  const Scene& scene() const { return scene_; }
  // Indexed by object id (entry 0 is the "no object" placeholder).
  const std::vector<ObjectInfo>& objects() const { return objects_; }
  const std::vector<Body>& statics() const { return statics_; }
  const std::vector<Seat>& seats() const { return seats_; }
  const std::vector<PersonTrack>& people() const { return people_; }
  const std::vector<MoverTrack>& movers() const { return movers_; }

  // Robot base pose on the floor (the odometry ground truth) and its velocity.
  Pose2 robot_pose(double t_s) const;
  double robot_speed_mps(double t_s) const;

  // A person's placement at t (followers resolved); nullopt-like: `present` false when absent.
  bool person_present(std::size_t index, double t_s) const;
  Placement person_placement(std::size_t index, double t_s) const;
  // Posed primitives of person/mover `index` at t (world frame), appended to `out`.
  void pose_person(std::size_t index, double t_s, std::vector<Primitive>& out) const;
  void pose_mover(std::size_t index, double t_s, std::vector<Primitive>& out) const;
  OrientedBox person_box(std::size_t index, double t_s) const;
  OrientedBox mover_box(std::size_t index, double t_s) const;
  bool mover_present(std::size_t index, double t_s) const;

 private:
  void add_static(const StaticSpec& spec);
  std::uint32_t add_object(ObjectClass c, std::string name);
  void build_people(std::uint64_t seed, double horizon_s);

  Scene scene_;
  std::vector<ObjectInfo> objects_;
  std::vector<Body> statics_;
  std::vector<Seat> seats_;
  std::vector<PersonTrack> people_;
  std::vector<MoverTrack> movers_;
  Timeline robot_;
};

struct Hit {
  double range_m = 0.0;
  std::uint32_t object_id = kNoObject;  // kNoObject: nothing within max_range
  ObjectClass object_class = ObjectClass::kNone;
  Part part = Part::kNone;  // the primitive's tag (a person's left shin, a table leg, ...)
  float reflectivity = 0.0f;
};

// Casts rays through a World posed at one time. Owned by one thread.
//
// prepare() poses the dynamic objects at t and keeps only the objects whose azimuth interval,
// seen from `origin` in the sensor frame, overlaps the wedge [centre ± half_width] (azimuth here
// is the mathematical one, atan2(y, x) in the sensor frame; half_width >= pi keeps everything).
// cast() then tests the floor/ceiling planes analytically and the kept objects only.
class RayCaster {
 public:
  explicit RayCaster(const World& world);

  void prepare(double t_s, const Pose3& sensor, double wedge_centre_rad, double wedge_half_rad);
  // `direction` must be a unit vector in the world frame.
  Hit cast(const Vec3& origin, const Vec3& direction, double max_range_m) const;
  std::size_t candidates() const { return candidates_.size(); }

 private:
  struct Candidate {
    Aabb bounds;
    const Primitive* base = nullptr;  // a static body's primitives, or nullptr for primitives_
    std::uint32_t first = 0;
    std::uint32_t count = 0;
    std::uint32_t id = kNoObject;
    ObjectClass object_class = ObjectClass::kNone;
  };
  bool in_wedge(const Aabb& box) const;
  void keep(const Body& body);

  const World& world_;
  std::vector<Candidate> candidates_;
  std::vector<Primitive> primitives_;
  std::vector<Primitive> scratch_;
  Eigen::Matrix3d sensor_from_world_ = Eigen::Matrix3d::Identity();
  Vec3 origin_ = Vec3::Zero();
  double wedge_centre_rad_ = 0.0;
  double wedge_half_rad_ = kPi;
};

}  // namespace motl::sim
