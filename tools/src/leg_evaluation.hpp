#pragma once
// Ground-truth labels and scores for the leg detector (`motl train-legs`, the held-out test, the
// benchmark).
//
// - A segment is a leg when more than half of its returns hit a person's leg (thigh or shin, as
//   the simulator tags them); furniture legs, castors and everything else are not.
// - People: the truth of a scan lists the legs of every person it hit. A person is at the
//   midpoint of their two legs where they cross the scan plane, and is "in view" when at least
//   one leg got min_leg_returns returns (a segment the detector can see: fewer is below the
//   segmentation's minimum). Detections (sensor frame) are matched one-to-one to the people the
//   scan hit, nearest first, within gate_m. Precision = matched detections / detections; recall
//   = matched people in view / people in view (a detection of someone barely visible is right,
//   but missing them is not counted).

#include <cstdint>
#include <vector>

#include "leg_scans.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/leg_features.hpp"

namespace motl::tools {

bool hits_leg(const sim::StepHit& hit);
bool is_leg_segment(const std::vector<sim::StepHit>& hits, const std::uint32_t* indices, std::size_t count);

struct BinaryScore {
  std::uint64_t tp = 0, fp = 0, tn = 0, fn = 0;
  void add(bool truth, bool predicted);
  std::uint64_t total() const { return tp + fp + tn + fn; }
  double accuracy() const;
  double precision() const;  // 0 when nothing was predicted positive
  double recall() const;     // 0 when there were no positives
};

struct PeopleScoring {
  double gate_m = 0.5;
  std::uint32_t min_leg_returns = 5;
};

struct PeopleScore {
  std::uint64_t detections = 0;
  std::uint64_t matched = 0;   // detections matched to a person the scan hit
  std::uint64_t in_view = 0;
  std::uint64_t found = 0;     // people in view matched by a detection
  double precision() const;
  double recall() const;
};

// `frame`: detections in the sensor frame of the scan (a LegDetector with LaserMount{}).
void score_people(const DetectionFrame& frame, const std::vector<sim::LegTruth>& legs, const PeopleScoring& scoring,
                  PeopleScore& score);

// The segments of a scan as the detector cuts them, with features and labels.
struct LegSamples {
  std::vector<LegFeatureVector> features;
  std::vector<std::uint8_t> is_leg;
  std::size_t size() const { return features.size(); }
  std::size_t legs() const;
};
void collect_leg_samples(const LabelledScan& scan, const LegSegmentationOptions& segmentation, LegSamples& out);

}  // namespace motl::tools
