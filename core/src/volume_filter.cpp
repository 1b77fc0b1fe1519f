#include "motl/core/volume_filter.hpp"

#include <cmath>

namespace motl {

Box3 bounding_box(const Eigen::Vector3f* points_m, std::size_t count) {
  Box3 box;
  if (count == 0) return box;
  box.min_m = box.max_m = points_m[0];
  for (std::size_t i = 1; i < count; ++i) {
    box.min_m = box.min_m.cwiseMin(points_m[i]);
    box.max_m = box.max_m.cwiseMax(points_m[i]);
  }
  return box;
}

bool is_human_sized(const Box3& box, const VolumeFilterOptions& o) {
  const Eigen::Vector3f size = box.size_m();
  // Written so that a NaN side fails.
  const bool tall = size.z() >= o.min_height_m && size.z() <= o.max_height_m;
  if (!(tall && size.x() <= o.max_width_m && size.y() <= o.max_depth_m)) return false;
  const bool wide = size.x() >= o.min_width_m, deep = size.y() >= o.min_depth_m;
  if (wide && deep) return true;
  if (!(o.min_thin_side_m > 0.0f)) return false;
  // The thin side must be the one along the line of sight (from the robot's origin to the box's
  // centre): a person seen head on is thin along it, a wall seen along a corridor across it.
  const Eigen::Vector3f centre = (box.min_m + box.max_m) * 0.5f;
  const bool sight_along_x = std::abs(centre.x()) >= std::abs(centre.y());
  if (wide) return !sight_along_x && size.y() >= o.min_thin_side_m && size.x() <= o.thin_max_across_m;
  return deep && sight_along_x && size.x() >= o.min_thin_side_m && size.y() <= o.thin_max_across_m;
}

}  // namespace motl
