#pragma once
// Points and revolutions of a spinning 3D LiDAR: the frame type that drivers produce and the
// 3D detection pipeline consumes.
//
// Frame: the sensor frame of REP-103, x forward (azimuth 0), y left, z up, metres. The VLP-16
// reports azimuth clockwise seen from above, so x = d·cos(ω)·cos(α), y = -d·cos(ω)·sin(α),
// z = d·sin(ω) with ω the laser's elevation and α the azimuth.

#include <cstdint>
#include <vector>

#include "motl/core/time.hpp"

namespace motl {

// Which return of a laser pulse a point is (VLP-16 manual §9.3.2). In single-return modes every
// point is kStrongest or kLast; in dual mode a pulse whose strongest and last returns coincide
// yields one point tagged kStrongestAndLast.
enum class ReturnKind : std::uint8_t { kStrongest = 0, kLast = 1, kStrongestAndLast = 2 };

struct LidarPoint {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float distance_m = 0.0f;
  float azimuth_deg = 0.0f;  // interpolated per firing and laser, [0, 360)
  std::uint8_t intensity = 0;  // calibrated reflectivity, 0..255
  std::uint8_t laser = 0;      // laser id as fired (0..15)
  std::uint8_t ring = 0;       // bottom-to-top ring index (0..15)
  ReturnKind return_kind = ReturnKind::kStrongest;
  TimeNs stamp_ns = 0;         // host-time stamp of the firing
};

// One full turn of the sensor, cut at a fixed azimuth.
struct Revolution {
  std::uint64_t index = 0;     // 0-based sequence number since the assembler started
  TimeNs start_ns = 0;         // stamp of the first firing sequence
  TimeNs end_ns = 0;           // stamp of the last firing sequence
  std::uint32_t packets = 0;   // data packets that contributed points
  std::uint32_t lost_packets = 0;  // packets missing inside this revolution (timestamp gaps)
  double completeness = 0.0;   // fraction of the 360 one-degree azimuth bins that were swept
  std::vector<LidarPoint> points;
};

}  // namespace motl
