#pragma once
// odom.csv (FORMATS.md): one odometry message a line, written by the simulator's recordings and
// by `motl bag import`, read by read_odometry_csv (tools/src/offline_run.hpp).

#include <cinttypes>
#include <cstdio>
#include <string>

#include "motl/core/odometry.hpp"

namespace motl::sim {

inline constexpr const char* kOdometryCsvHeader = "stamp_ns,x_m,y_m,yaw_rad,forward_mps,left_mps,yaw_rate_radps\n";

inline std::string odometry_csv_line(const Odometry& o) {
  char line[200];
  std::snprintf(line, sizeof line, "%" PRId64 ",%.6f,%.6f,%.7f,%.5f,%.5f,%.6f\n", o.stamp_ns, o.x_m, o.y_m, o.yaw_rad,
                o.forward_mps, o.left_mps, o.yaw_rate_radps);
  return line;
}

}  // namespace motl::sim
