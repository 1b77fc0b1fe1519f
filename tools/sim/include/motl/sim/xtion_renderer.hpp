#pragma once
// The ASUS Xtion PRO LIVE depth camera model: renders a World into depth frames as OpenNI2 hands
// them out (ONI_PIXEL_FORMAT_DEPTH_1_MM: uint16 mm, 0 = no data; motl/core/depth_image.hpp).
//
// A global shutter at 30 fps: frame n is exposed at stamp_of(n), the world and the camera are posed
// at that instant and every pixel's ray is cast from the camera through its pinhole
// (intrinsics_from_fov, principal point at the image centre). A pixel holds the depth along the
// optical axis (z, not the ray's length) with noise σ_z ∝ z², in mm; 0 outside
// [min_range_m, max_range_m], for rays that hit nothing, and for the holes dropped at depth edges
// (scene.hpp, XtionSpec).
//
// Cost: 640×480 is 307 200 rays, 17–45 ms a frame on one core. With ray_step k > 1 only a grid
// every k pixels is cast, plus the centre of each block whose four corners saw the same part of
// the same object (or nothing); when the centre agrees with the corners' plane the block is
// filled by interpolating 1/z, which is exact on planes (a plane's depth is z = d / (n·m(u, v))
// with m linear in u and v). Every other block is cast pixel by pixel, so silhouettes keep full
// resolution. The default k = 4 casts 13–25 % of the rays: 3–6 ms a frame in the shipped scenes,
// 12–16 ms for a view filled with six people, furniture and a wall
// (tests/unit/xtion_renderer_test.cpp prints the figures).
//
// The device timestamp is the camera's microsecond counter (OpenNI2 VideoFrameRef::getTimestamp),
// running from an uptime at sim time 0 drawn from the seed (or XtionSpec::uptime_s) at
// 1 + clock_drift_ppm · 1e-6 of the sim clock. receive_ns is when the host holds the whole frame.
//
// Owned by one thread. Deterministic: the same world, spec, start and seed give the same frames.
// Its random streams are its own (mix_seed streams 7 and 8), so turning the Xtion on or off
// changes nothing else a scene renders.

#include <cstdint>
#include <vector>

#include "motl/core/depth_image.hpp"
#include "motl/core/time.hpp"
#include "motl/sim/rng.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {

struct RenderedDepthFrame {
  std::uint64_t index = 0;               // frames since the start
  TimeNs stamp_ns = 0;                   // sim clock (UTC ns) of the exposure
  std::uint64_t device_timestamp_us = 0; // the camera's counter at stamp_ns
  TimeNs receive_ns = 0;                 // the host holds the frame (sim clock): stamp + transport
                                         // delay + jitter; increases strictly frame to frame
  Pose3 camera_pose;                     // world_from_camera body frame (x forward, y left, z up)
  DepthImage image;                      // stamp_ns = the exposure, sequence = index
  // Per pixel, row-major like image.depth_mm: what the pixel saw, kNoObject (and Part::kNone)
  // wherever the depth is 0.
  std::vector<std::uint16_t> object_id;
  std::vector<Part> part;
  std::size_t rays = 0;                  // rays cast for this frame (ray_step's saving)
};

// The optical frame (x right, y down, z forward) in the camera body frame (x forward, y left,
// z up): p_body = body_from_optical() · p_optical.
Eigen::Matrix3d body_from_optical();

class XtionRenderer {
 public:
  // `start_utc_ns` is sim time 0. Throws std::invalid_argument for a spec out of range.
  XtionRenderer(const World& world, const XtionSpec& spec, TimeNs start_utc_ns, std::uint64_t seed);

  // Renders the next frame into `out` (buffers are reused).
  void render(RenderedDepthFrame& out);

  const XtionSpec& spec() const { return spec_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  TimeNs start_utc_ns() const { return start_ns_; }
  TimeNs next_stamp_ns() const { return stamp_of(next_index_); }
  TimeNs stamp_of(std::uint64_t index) const {
    return start_ns_ + phase_ns_ + static_cast<TimeNs>(index) * kNsPerS / spec_.fps;
  }
  std::uint64_t device_timestamp_us(TimeNs utc_ns) const;
  double sim_time_s(TimeNs utc_ns) const { return static_cast<double>(utc_ns - start_ns_) * 1e-9; }
  // world_from_camera body frame at a sim-clock time.
  Pose3 camera_pose(TimeNs utc_ns) const;
  // The unit ray of pixel (u, v) in the camera body frame, and its optical-axis component
  // (depth z = that · range along the ray). u, v may lie outside the image.
  Vec3 pixel_ray(double u, double v) const;

 private:
  struct Sample {
    // Depth along the optical axis (float: 8-byte samples halve the per-pixel memory traffic, and
    // 24 bits resolve 0.3 µm at 3.5 m); infinity for nothing within the cast range.
    float z_m = 0.0f;
    std::uint16_t id = kNoObject;
    Part part = Part::kNone;
  };
  Sample cast(const Pose3& pose, int u, int v) const;
  void prepare_columns(double t_s, const Pose3& pose, int u_first, int u_last);
  void cast_geometry(double t_s, const Pose3& pose);
  void fill_block(const Pose3& pose, const Sample& s00, const Sample& s10, const Sample& s01, const Sample& s11,
                  int u0, int u1, int v0, int v1, bool last_column, bool last_row);
  void measure(RenderedDepthFrame& out);

  const World& world_;
  XtionSpec spec_;
  CameraIntrinsics intrinsics_;
  TimeNs start_ns_;
  TimeNs phase_ns_ = 0;  // first frame's exposure after sim time 0, in [0, period)
  double counter_at_start_us_ = 0.0;
  std::vector<double> column_slope_;  // the body-frame ray (1, column_slope_[u], row_slope_[v])
  std::vector<double> row_slope_;
  double cast_depth_m_ = 0.0;         // rays are cast to this depth (max range + noise margin)
  std::uint64_t next_index_ = 0;
  TimeNs last_receive_ns_ = 0;
  std::size_t rays_ = 0;
  Rng rng_;        // depth noise and edge holes
  Rng transport_;  // frame phase, device uptime, receive-time jitter
  RayCaster caster_;
  std::vector<Sample> nodes_;     // the ray_step grid
  std::vector<Sample> geometry_;  // per pixel, before noise and holes
};

}  // namespace motl::sim
