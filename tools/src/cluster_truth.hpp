#pragma once
// Ground truth for clusters of a labelled revolution: which object each cluster's points hit,
// and how well its box overlaps each person's visible box (the axis-aligned box of every point
// that hit the person in that revolution, sensor frame). Used by `motl eval` (VOC matching,
// IoU > 0.5), by the offline baseline's labels and by the label-audit figures.
//
// Two boxes per person: the strict one (every return, down to the floor) is the headline of the
// evaluation; the surviving one holds only the returns the height filter keeps, with its low band
// when the segmentation gives it back to the clusters (README "3D detection"), i.e. the best box
// any cluster of the pipeline can have. The paper's pipeline never sees a person's lowest 0.2 m,
// so for some people even a perfect cluster has IoU <= 0.5 with the strict box; the surviving box
// measures the segmentation without that handicap.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "labelled_revolutions.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/height_filter.hpp"
#include "motl/core/volume_filter.hpp"

namespace motl::tools {

struct VisiblePerson {
  std::uint32_t object_id = 0;
  Box3 box;                 // sensor frame, of every point that hit this person
  std::uint32_t points = 0;
  // Filled only by the overload of visible_people() that takes the filtered cloud.
  Box3 surviving_box;                // sensor frame, of the points that pass the height filter
  std::uint32_t surviving_points = 0;
  bool surviving_human_sized = false;  // their robot-frame box passes the volume filter
};

struct ClusterTruth {
  Box3 box;                         // sensor frame, of the cluster's points
  std::uint32_t majority_object = 0;  // object most of its points hit (0 = none)
  sim::ObjectClass majority_class = sim::ObjectClass::kNone;
  double majority_fraction = 0.0;
  std::uint32_t best_person = 0;    // the person with the highest IoU (0 = none overlaps)
  double best_iou = 0.0;
  std::uint32_t best_person_surviving = 0;  // the same against the surviving boxes
  double best_iou_surviving = 0.0;
};

// Every person visible in the revolution, ordered by object id.
std::vector<VisiblePerson> visible_people(const LabelledRevolution& revolution);
// The same with the surviving boxes: `filtered` is filter_height() of this revolution with the
// pipeline's options, `volume` the pipeline's volume filter.
std::vector<VisiblePerson> visible_people(const LabelledRevolution& revolution, const FilteredCloud& filtered,
                                          const VolumeFilterOptions& volume);

// Annotated people: one per box (id, sensor-frame box as drawn, kept as the strict box), with the
// returns inside it (whoever they hit) as its points and those that pass the height filter as its
// surviving ones. Ordered as given.
std::vector<VisiblePerson> boxed_people(const Revolution& revolution, const FilteredCloud& filtered,
                                        const VolumeFilterOptions& volume,
                                        const std::vector<std::pair<std::uint32_t, Box3>>& boxes);

// Truth of one cluster given the indices of its points in revolution.points.
ClusterTruth cluster_truth(const LabelledRevolution& revolution, const std::vector<std::uint32_t>& indices,
                           const std::vector<VisiblePerson>& people);

// Whether the point lies in the box (faces included).
bool contains(const Box3& box, const LidarPoint& p);

// The axis-aligned box (sensor frame) of the points `indices` of a revolution.
Box3 points_box(const Revolution& revolution, const std::vector<std::uint32_t>& indices);

// Intersection over union of two axis-aligned boxes (0 when either is empty).
double iou(const Box3& a, const Box3& b);

}  // namespace motl::tools
