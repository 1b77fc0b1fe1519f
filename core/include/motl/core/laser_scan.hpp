#pragma once
// One sweep of a 2D LiDAR (the Hokuyo UTM-30LX) as the detection stage receives it: ranges in the
// sensor frame, each with its own time. Shared by the SCIP driver (which fills it from a scan
// reply), the simulator, recordings and the leg detector.
//
// Sensor frame (REP-103): x forward, y left, z up; the angle of a range grows counter-clockwise
// seen from above, angle 0 straight ahead. A range that is not a measurement (the sensor's error
// codes below DMIN: no echo, too near, ...) is stored as NaN; its error code is kept in
// `error_code` for the statistics.

#include <cstdint>
#include <vector>

#include "motl/core/time.hpp"

namespace motl {

inline constexpr std::uint16_t kBeyondMaxRangeCode = 0xFFFF;

struct LaserScan {
  // Host timeline (ARCHITECTURE.md "Time") of the measurement of range_m[0]; range_m[i] was
  // measured at first_step_ns + i * step_period_ns.
  TimeNs first_step_ns = 0;
  TimeNs step_period_ns = 0;
  double first_angle_rad = 0.0;      // angle of range_m[0]
  double angle_increment_rad = 0.0;  // between consecutive ranges (> 0: counter-clockwise)
  float min_range_m = 0.0f;          // DMIN
  float max_range_m = 0.0f;          // DMAX
  std::vector<float> range_m;        // NaN: no measurement
  std::vector<float> intensity;      // empty when the scan carried none (MD); else one per range
  // Empty, or one per range: the raw value when < DMIN, kBeyondMaxRangeCode for a value > DMAX
  // (which no sensor sends), 0 for a measurement.
  std::vector<std::uint16_t> error_code;
  std::uint64_t sequence = 0;        // scans since the driver started (gaps = lost scans)

  // Time of the scan as a whole, the stamp of the DetectionFrame made from it: the middle step.
  TimeNs stamp_ns() const {
    return first_step_ns + static_cast<TimeNs>(range_m.size() / 2) * step_period_ns;
  }
  double angle_rad(std::size_t i) const {
    return first_angle_rad + static_cast<double>(i) * angle_increment_rad;
  }
};

}  // namespace motl
