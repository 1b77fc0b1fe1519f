#pragma once
// The human volume filter of Yan et al. (IROS 2018 §III; original-implementation notes §2 step 4):
// a cluster can be a person only if its axis-aligned box is w, d in [0.2, 1.0] m and h in
// [0.2, 2.0] m, bounds inclusive. Clusters that pass are classified; those that fail are the
// negative samples of the label generator. The box is in the robot frame (the original uses the
// sensor frame, the same thing for a level sensor).
//
// min_thin_side_m > 0 (the separated segmentation's default, not the paper's) lets at most one
// horizontal side fall short of its minimum, down to min_thin_side_m, when it is the side along
// the line of sight (the axis of the box centre's larger coordinate). A person seen head on shows
// only their near surface: along the line of sight their box is 0.1-0.18 m, and the paper's
// filter turns a standing person into a negative sample. The side across the line of sight must
// then be at most thin_max_across_m (shoulders). A wall seen along a corridor is as thin, but
// across the line of sight.

#include <cstddef>

#include <Eigen/Core>

#include "motl/core/detection.hpp"

namespace motl {

struct VolumeFilterOptions {
  float min_width_m = 0.2f;   // Δx
  float max_width_m = 1.0f;
  float min_depth_m = 0.2f;   // Δy
  float max_depth_m = 1.0f;
  float min_height_m = 0.2f;  // Δz
  float max_height_m = 2.0f;
  float min_thin_side_m = 0.0f;  // 0: off (the paper's filter)
  float thin_max_across_m = 1.0f;  // with a thin side: the other side at most this
};

// Axis-aligned box of `count` points (a zero box at the origin when count is 0).
Box3 bounding_box(const Eigen::Vector3f* points_m, std::size_t count);

bool is_human_sized(const Box3& box, const VolumeFilterOptions& options);

}  // namespace motl
