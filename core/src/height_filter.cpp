#include "motl/core/height_filter.hpp"

#include <cmath>

namespace motl {

void FilteredCloud::clear() {
  index.clear();
  sensor_m.clear();
  robot_m.clear();
  range_m.clear();
  intensity.clear();
  above_m.clear();
  low_index.clear();
  low_robot_m.clear();
  low_range_m.clear();
  low_intensity.clear();
}

void filter_height(const Revolution& revolution, const HeightFilterOptions& options, FilteredCloud& out) {
  out.clear();
  const float min_sq = options.min_range_m * options.min_range_m;
  const float max_sq = options.max_range_m * options.max_range_m;
  const Eigen::Matrix3f rotation = options.sensor_to_robot.linear();
  const Eigen::Vector3f translation = options.sensor_to_robot.translation();
  const float above_max_m = options.z_max_m + options.above_band_m;
  const float low_min_m = options.z_min_m - options.low_band_m;
  for (std::size_t i = 0; i < revolution.points.size(); ++i) {
    const LidarPoint& point = revolution.points[i];
    const Eigen::Vector3f p(point.x_m, point.y_m, point.z_m);
    const float d2 = p.squaredNorm();
    // Written so that NaN fails every test.
    if (!(d2 >= min_sq && d2 <= max_sq) || !std::isfinite(d2)) continue;
    const Eigen::Vector3f q = rotation * p + translation;
    if (!(q.z() >= options.z_min_m && q.z() <= options.z_max_m)) {
      if (q.z() > options.z_max_m && q.z() <= above_max_m) {
        out.above_m.push_back(q);
      } else if (options.low_band_m > 0.0f && q.z() < options.z_min_m && q.z() >= low_min_m) {
        out.low_index.push_back(static_cast<std::uint32_t>(i));
        out.low_robot_m.push_back(q);
        out.low_range_m.push_back(std::sqrt(d2));
        out.low_intensity.push_back(point.intensity);
      }
      continue;
    }
    out.index.push_back(static_cast<std::uint32_t>(i));
    out.sensor_m.push_back(p);
    out.robot_m.push_back(q);
    out.range_m.push_back(std::sqrt(d2));
    out.intensity.push_back(point.intensity);
  }
}

}  // namespace motl
