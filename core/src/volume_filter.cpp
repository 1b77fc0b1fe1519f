#include "motl/core/volume_filter.hpp"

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
  return size.x() >= o.min_width_m && size.x() <= o.max_width_m &&   //
         size.y() >= o.min_depth_m && size.y() <= o.max_depth_m &&   //
         size.z() >= o.min_height_m && size.z() <= o.max_height_m;
}

}  // namespace motl
