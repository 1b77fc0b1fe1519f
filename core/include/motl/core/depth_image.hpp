#pragma once
// One depth frame of an RGB-D camera (the ASUS Xtion PRO LIVE) as the detection stage receives
// it: millimetres per pixel, 0 = no data (OpenNI2's ONI_PIXEL_FORMAT_DEPTH_1_MM). Shared by the
// OpenNI2 driver (which fills it from a VideoFrameRef), the simulator, recordings and the
// upper-body detector.
//
// Camera optical frame (REP-103 "_optical"): x right, y down, z forward along the optical axis.
// Pixel (u, v) with depth z sees the point ((u − cx)·z/fx, (v − cy)·z/fy, z). Row 0 is the top of
// the image; column 0 is the left as the camera looks (the image is not mirrored).

#include <cmath>
#include <cstdint>
#include <vector>

#include "motl/core/time.hpp"

namespace motl {

// Pinhole intrinsics of the depth image, in pixels.
struct CameraIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
};

// As OpenNI2 clients compute them (PCL: f = width / (2·tan(hfov/2))), principal point at the
// image centre.
inline CameraIntrinsics intrinsics_from_fov(int width, int height, double hfov_rad, double vfov_rad) {
  CameraIntrinsics k;
  k.fx = static_cast<double>(width) / (2.0 * std::tan(hfov_rad / 2.0));
  k.fy = static_cast<double>(height) / (2.0 * std::tan(vfov_rad / 2.0));
  k.cx = (static_cast<double>(width) - 1.0) / 2.0;
  k.cy = (static_cast<double>(height) - 1.0) / 2.0;
  return k;
}

struct DepthImage {
  TimeNs stamp_ns = 0;         // host timeline (ARCHITECTURE.md "Time") of the exposure
  std::uint64_t sequence = 0;  // frames since the driver started (gaps = lost frames)
  int width = 0;
  int height = 0;
  CameraIntrinsics intrinsics;
  std::vector<std::uint16_t> depth_mm;  // row-major, width·height values, 0 = no data

  std::uint16_t at(int u, int v) const {
    return depth_mm[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }
};

// Where the camera sits on the robot base (REP-103 base frame on the floor: x forward, y left,
// z up). yaw/pitch/roll turn the camera's body frame (x forward, y left, z up) from the robot's;
// pitch > 0 tilts the camera down. The optical frame is the body frame with x→z, −y→x, −z→y.
struct CameraMount {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

}  // namespace motl
