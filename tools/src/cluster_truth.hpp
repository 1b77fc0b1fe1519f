#pragma once
// Ground truth for clusters of a labelled revolution: which object each cluster's points hit,
// and how well its box overlaps each person's visible box (the axis-aligned box of every point
// that hit the person in that revolution, sensor frame). Used by `motl eval` (VOC matching,
// IoU > 0.5), by the offline baseline's labels and by the label-audit figures.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "labelled_revolutions.hpp"
#include "motl/core/detection.hpp"

namespace motl::tools {

struct VisiblePerson {
  std::uint32_t object_id = 0;
  Box3 box;                 // sensor frame, of every point that hit this person
  std::uint32_t points = 0;
};

struct ClusterTruth {
  Box3 box;                         // sensor frame, of the cluster's points
  std::uint32_t majority_object = 0;  // object most of its points hit (0 = none)
  sim::ObjectClass majority_class = sim::ObjectClass::kNone;
  double majority_fraction = 0.0;
  std::uint32_t best_person = 0;    // the person with the highest IoU (0 = none overlaps)
  double best_iou = 0.0;
};

// Every person visible in the revolution, ordered by object id.
std::vector<VisiblePerson> visible_people(const LabelledRevolution& revolution);

// Truth of one cluster given the indices of its points in revolution.points.
ClusterTruth cluster_truth(const LabelledRevolution& revolution, const std::vector<std::uint32_t>& indices,
                           const std::vector<VisiblePerson>& people);

// Intersection over union of two axis-aligned boxes (0 when either is empty).
double iou(const Box3& a, const Box3& b);

}  // namespace motl::tools
