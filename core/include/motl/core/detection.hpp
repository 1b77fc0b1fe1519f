#pragma once
// What every detector hands the tracker, and what the label generator turns into samples.
// Shared by the 3D pipeline (this issue) and the 2D-leg and RGB-D upper-body detectors (later
// issues), which plug in by producing the same DetectionFrame.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "motl/core/time.hpp"

namespace motl {

// Yan et al. 2017 feature vector (README "3D detection" documents each entry and our choices).
inline constexpr std::size_t kFeatureCount = 61;
// Changes whenever the definition of any feature changes; stored in model files so a model is
// never used with features it was not trained on.
inline constexpr std::uint32_t kFeatureDefinitionId = 0x4D460001;  // "MF" v1
using FeatureVector = std::array<float, kFeatureCount>;

enum class DetectorId : std::uint8_t { kLidar3d = 0, kLegs2d = 1, kUpperBodyRgbd = 2 };
inline constexpr std::size_t kDetectorCount = 3;
const char* to_string(DetectorId detector);

// Axis-aligned box, metres.
struct Box3 {
  Eigen::Vector3f min_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f max_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f size_m() const { return max_m - min_m; }
};

struct Detection {
  DetectorId detector = DetectorId::kLidar3d;
  TimeNs stamp_ns = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // robot frame on input to the tracker
  // P(human | x, d) as the detector reports it, before the per-detector transformation of the
  // label generator. Detectors without a probability report a negative value.
  double probability = -1.0;
  std::uint64_t cluster_id = 0;  // 3D: unique id of the cluster (0 for other detectors)
  // 3D: the cluster's features (shared, immutable), so a track can turn them into samples.
  std::shared_ptr<const FeatureVector> features;
  Box3 box;                      // 3D: the cluster's box in the robot frame
  float above_gap_m = std::numeric_limits<float>::infinity();  // 3D: Cluster3d::above_gap_m
  bool on_static_structure = false;  // 3D: Cluster3d::on_static_structure
};

// One sensor frame's detections, in the robot frame at `stamp_ns`.
struct DetectionFrame {
  DetectorId detector = DetectorId::kLidar3d;
  TimeNs stamp_ns = 0;
  std::vector<Detection> detections;
};

// A labelled training sample for the 3D classifier.
struct Sample {
  FeatureVector features{};
  std::int8_t label = 0;    // +1 human, -1 not human
  TimeNs stamp_ns = 0;
  std::uint64_t source_id = 0;  // track id (positives) or cluster id (negatives), for audits
  std::uint64_t cluster_id = 0;  // the 3D cluster the features came from (Detection::cluster_id)
  // A finished trajectory's sample (label_trajectory), not a volume-filter negative: such
  // negatives are human-sized and come seldom, so LearnerOptions::pace_negatives does not hold
  // them back. Not persisted: it matters only when the sample is added.
  bool from_trajectory = false;
};

}  // namespace motl
