#pragma once
// The paper's evaluation protocol on simulated recordings (ARCHITECTURE.md "Evaluation"):
// average precision of the 3D human classifier on held-out frames of a different recording,
// for each iteration of online learning and for an offline classifier trained on ground truth.
//
// A test detection is a cluster that passes the volume filter, scored by the classifier. It is a
// true positive when its box overlaps a person's visible box (every point that hit the person,
// sensor frame) by IoU > 0.5 and that person was not matched by a higher-scored detection (VOC
// matching); people with fewer than min_person_points points are "don't care": detections on
// them are neither true nor false, and they are not counted as positives.

#include <cstdint>
#include <string>
#include <vector>

#include "labelled_revolutions.hpp"
#include "motl/core/average_precision.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/daemon/perception_stages.hpp"

namespace motl::tools {

struct TestSetOptions {
  std::size_t frames = 100;               // revolutions, evenly spread over the recording
  std::uint32_t min_person_points = 10;   // fewer: don't care
  double iou_threshold = 0.5;
};

struct TestCluster {
  FeatureVector features{};
  std::uint32_t frame = 0;
  std::uint32_t person = 0;  // the person it overlaps by IoU > threshold (0 = none)
  bool dont_care = false;    // it overlaps a don't-care person
  float range_m = 0.0f;      // from the sensor, for near/far breakdowns
};

struct TestSet {
  std::vector<TestCluster> clusters;   // human-sized clusters of the test frames
  std::size_t frames = 0;
  std::size_t people = 0;              // counted people (positives), summed over frames
  std::size_t people_clustered = 0;    // of those, with a human-sized cluster at IoU > threshold
  std::size_t dont_care_people = 0;
  double clustering_recall() const {
    return people == 0 ? 0.0 : static_cast<double>(people_clustered) / static_cast<double>(people);
  }
};

// Reads the test recording twice (to count, then to pick evenly spaced revolutions).
TestSet build_test_set(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                       const TestSetOptions& options);

struct Score {
  double ap = 0.0;
  std::vector<PrPoint> curve;
};

// VOC matching of the test clusters scored by `model`, then all-point AP.
Score score_model(const TestSet& test, const Model& model);

struct BaselineOptions {
  std::size_t positives = 2100;  // ground-truth human clusters (human-sized, mostly person)
  std::size_t negatives = 2100;  // random non-human clusters
  std::uint64_t seed = 0x4241534CULL;
};

// Samples the baseline's training set from every revolution of the training recording by
// reservoir sampling (deterministic) and trains it with `svm` (iteration 0).
Model train_offline_baseline(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                             const SvmOptions& svm, const BaselineOptions& options, std::size_t* positives_used,
                             std::size_t* negatives_used);

}  // namespace motl::tools
