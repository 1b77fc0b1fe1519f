#pragma once
// The label generator G of Yan et al. (IROS 2018 §III-C): a finished trajectory's detections by
// all detectors give its probability of being a person,
//
//   odds = Π_i Π_j P(y|x_i,d_j) / (1 − P(y|x_i,d_j))          (Eq. 1–2)
//   P(Y_T|X_T,D) = odds / (1 + odds)                          (Eq. 3)
//
// and the 3D clusters of a trajectory with P >= σ_t (0.7, Eq. 4) become positive samples.
// Negatives are the clusters that fail the volume filter (volume_filter_negative()), and, off by
// default, the clusters of static non-human trajectories (the IROS 2017 N-expert).
//
// The product is taken as a sum of log-odds, the same number without overflow. Each P is first
// mapped by its detector's transformation (the paper gives non-probabilistic detectors 0.5, i.e.
// odds 1: no evidence either way) and then clamped into [1 − c, c] (c = 0.99: odds at most 99,
// where the original used odds 100 for P == 1 and nothing for P == 0, which gave 0·∞).
// Detections with no probability (negative after the transformation, e.g. 3D detections made
// before a classifier existed) do not enter the product.
//
// Modes (`LabelMode`):
//  - k3dOnly: the 3D LiDAR alone. Iteration 0 (no 3D probabilities on the trajectory): a
//    trajectory is human iff it moves like a person (the P-expert, below). Once 3D detections
//    carry the classifier's probability: human iff P(Eq. 3) >= σ_t, or it moves like a person
//    and P >= motion_veto_probability (0.3, the melodic code's non-human threshold): the
//    classifier can then veto a walking-speed trolley that the P-expert alone lets through (the
//    paper's known weakness of motion-only labelling).
//  - k3dPlus2d, k3dPlusRgbd, kAll: the 3D detector plus the static detector(s) of the mode;
//    detections of detectors outside the mode are ignored. As in the authors' code a trajectory
//    must have been seen by at least min_static_detections static-detector detections; then at
//    iteration 0 it is human, afterwards human iff P(Eq. 3 over all the mode's detectors) >= σ_t.
//
// P-expert (IROS 2017; original-implementation.md §5), on the filtered track estimates stored
// with each associated detection: path length Σ‖Δp‖ >= 3.0 m, mean speed in [0.3, 1.0] m/s with
// the true speed ‖v‖ (the original averaged |vx + vy|), and at least min_in_range_fraction (0.5)
// of the detections with a speed in that range (a consistency test: a track that jumps once and
// stands still otherwise does not pass on its mean alone).
// N-expert: path <= 0.2 m, mean speed <= 0.2 m/s, mean var(x)+var(y) <= 0.02 m².
//
// Pure functions; thread-compatible.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/tracker.hpp"

namespace motl {

enum class LabelMode : std::uint8_t { k3dOnly, k3dPlus2d, k3dPlusRgbd, kAll };
const char* to_string(LabelMode mode);
// The detectors whose detections count in `mode`.
bool uses_detector(LabelMode mode, DetectorId detector);

enum class ProbabilityTransform : std::uint8_t {
  kIdentity,  // the detector's own P(human); a negative value means "none"
  kFixed,     // every detection gets fixed_probability (0.5 for detectors without a score)
};

struct DetectorProbabilityOptions {
  ProbabilityTransform transform = ProbabilityTransform::kIdentity;
  double fixed_probability = 0.5;
};

struct HumanExpertOptions {  // P-expert
  double min_path_m = 3.0;
  double min_speed_mps = 0.3;
  // The original's 1.0 m/s bounded |vx + vy|, not the speed: for a person walking at 1.4 m/s
  // that quantity ranges from 1.4 (along an axis) to 2.0 (diagonally) or 0 (the other diagonal).
  // With the true speed, 1.0 m/s rejects most ordinary walkers (1.0–1.6 m/s) and keeps the slow
  // machines; 1.8 m/s keeps walking and rejects running and vehicles.
  double max_speed_mps = 1.8;
  double min_in_range_fraction = 0.5;
};

struct StaticExpertOptions {  // N-expert
  bool enabled = false;
  double max_path_m = 0.2;
  double max_speed_mps = 0.2;
  double max_variance_m2 = 0.02;
};

struct LabelGeneratorOptions {
  LabelMode mode = LabelMode::k3dOnly;
  double sigma_t = 0.7;                  // Eq. 4 threshold
  double probability_clamp = 0.99;       // P into [1 − c, c] before the odds
  double motion_veto_probability = 0.3;  // 3D-only, with a classifier: see above
  std::size_t min_static_detections = 1; // multisensor modes
  // 3D: identity (the SVM's probability); legs and upper body: fixed 0.5, as in the paper.
  std::array<DetectorProbabilityOptions, kDetectorCount> detectors{
      {{ProbabilityTransform::kIdentity, 0.5},
       {ProbabilityTransform::kFixed, 0.5},
       {ProbabilityTransform::kFixed, 0.5}}};
  HumanExpertOptions human;
  StaticExpertOptions static_expert;
};

enum class TrajectoryDecision : std::uint8_t { kHuman, kStatic, kRejected };
const char* to_string(TrajectoryDecision decision);

// Why the decision was taken, for logs and evaluation.
enum class DecisionReason : std::uint8_t {
  kMotion,             // P-expert (3D-only, iteration 0)
  kProbability,        // P(Eq. 3) >= σ_t
  kMotionNotVetoed,    // P-expert and P >= motion_veto_probability
  kStaticDetector,     // multisensor, iteration 0: seen by a static detector
  kStaticTrajectory,   // N-expert
  kVetoed,             // moved like a person but the classifier said no
  kNoStaticDetection,  // multisensor: never seen by a static detector
  kLowProbability,
  kNotHumanMotion,
};
const char* to_string(DecisionReason reason);

struct TrajectoryMotion {
  double path_length_m = 0.0;
  double mean_speed_mps = 0.0;
  double in_range_fraction = 0.0;   // of detections with speed in the P-expert's range
  double mean_variance_m2 = 0.0;    // mean var(x) + var(y)
  double duration_s = 0.0;
};

struct TrajectoryDiagnostics {
  std::uint64_t track_id = 0;
  TimeNs start_ns = 0;
  TimeNs end_ns = 0;
  TrajectoryDecision decision = TrajectoryDecision::kRejected;
  DecisionReason reason = DecisionReason::kNotHumanMotion;
  // P(Eq. 3) over the detections that carry a probability; NaN when none does.
  double probability = std::numeric_limits<double>::quiet_NaN();
  double log_odds = 0.0;
  std::size_t probabilities_used = 0;  // factors in the product
  std::array<std::size_t, kDetectorCount> detections{};  // per detector, in the mode
  TrajectoryMotion motion;
  std::size_t clusters = 0;  // distinct 3D clusters with features on the trajectory
  std::size_t samples = 0;
};

struct TrajectoryLabels {
  std::vector<Sample> samples;  // one per distinct 3D cluster with features; empty if rejected
  TrajectoryDiagnostics diagnostics;
};

// The motion statistics of the P/N-experts over a track's history.
TrajectoryMotion trajectory_motion(const Track& track, const HumanExpertOptions& human);
bool moves_like_person(const TrajectoryMotion& motion, const HumanExpertOptions& options);
bool is_static_trajectory(const TrajectoryMotion& motion, const StaticExpertOptions& options);

// Labels one finished trajectory (Tracker::take_finished()). Positives: label +1, source_id =
// track id; N-expert negatives: label −1, source_id = cluster id. Each sample's stamp is its
// detection's.
TrajectoryLabels label_trajectory(const Track& track, const LabelGeneratorOptions& options);

// A cluster that failed the volume filter (Cluster3d::human_sized == false) as a negative
// sample; the 3D detection thread can hand these straight to the learner.
Sample volume_filter_negative(const FeatureVector& features, TimeNs stamp_ns, std::uint64_t cluster_id);

}  // namespace motl
