// The label generator on scripted trajectories: Eq. 1–4, the 3D-only P-expert with the
// classifier's veto, the N-expert, and the multisensor modes.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "motl/core/label_generator.hpp"
#include "motl/core/tracker.hpp"

namespace motl {
namespace {

constexpr TimeNs kT0 = 1767268800LL * kNsPerS;

// A track observed at 10 Hz for `duration_s`, moving at `velocity` from (3, 0); every 3D
// detection is a distinct cluster carrying `probability` (negative: no classifier yet).
Track scripted(double duration_s, Eigen::Vector2d velocity, double probability,
               DetectorId detector = DetectorId::kLidar3d, std::uint64_t id = 7) {
  Track t;
  t.id = id;
  const int n = static_cast<int>(std::lround(duration_s * 10.0)) + 1;
  for (int i = 0; i < n; ++i) {
    TrackObservation o;
    o.detector = detector;
    o.stamp_ns = kT0 + i * 100 * kNsPerMs;
    o.filtered_position_m = Eigen::Vector2d(3.0, 0.0) + velocity * (0.1 * i);
    o.position_odom_m = o.filtered_position_m;
    o.filtered_velocity_mps = velocity;
    o.position_variance_m2 = 0.01;
    o.probability = probability;
    if (detector == DetectorId::kLidar3d) {
      o.cluster_id = 1000 + static_cast<std::uint64_t>(i);
      auto f = std::make_shared<FeatureVector>();
      (*f)[0] = static_cast<float>(i);
      o.features = f;
    }
    t.history.push_back(o);
  }
  return t;
}

TEST(LabelGeneratorTest, AWalkingPersonGivesOnePositivePerCluster) {
  const Track t = scripted(6.0, {0.8, 0.0}, -1.0);  // 4.8 m at 0.8 m/s, iteration 0
  const TrajectoryLabels l = label_trajectory(t, LabelGeneratorOptions{});
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(l.diagnostics.reason, DecisionReason::kMotion);
  EXPECT_TRUE(std::isnan(l.diagnostics.probability));  // no probabilities yet
  EXPECT_NEAR(l.diagnostics.motion.path_length_m, 4.8, 1e-9);
  EXPECT_NEAR(l.diagnostics.motion.mean_speed_mps, 0.8, 1e-9);
  ASSERT_EQ(l.samples.size(), t.history.size());
  for (std::size_t i = 0; i < l.samples.size(); ++i) {
    EXPECT_EQ(l.samples[i].label, 1);
    EXPECT_EQ(l.samples[i].source_id, 7u);
    EXPECT_EQ(l.samples[i].features[0], static_cast<float>(i));
    EXPECT_EQ(l.samples[i].stamp_ns, t.history[i].stamp_ns);
    EXPECT_EQ(l.samples[i].cluster_id, t.history[i].cluster_id);  // for label audits
  }
  EXPECT_EQ(l.diagnostics.samples, l.samples.size());
}

TEST(LabelGeneratorTest, TheTrueSpeedCountsNotVxPlusVy) {
  // 1.4 m/s diagonally: |vx + vy| = 1.98 would fail the original's test, ‖v‖ = 1.4 passes.
  const double c = 1.4 / std::sqrt(2.0);
  EXPECT_EQ(label_trajectory(scripted(6.0, {c, c}, -1.0), {}).diagnostics.decision, TrajectoryDecision::kHuman);
  // A person walking along x at 1.5 m/s passes; running (2.5 m/s) and too short (2 m) do not.
  EXPECT_EQ(label_trajectory(scripted(6.0, {1.5, 0.0}, -1.0), {}).diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(label_trajectory(scripted(8.0, {2.5, 0.0}, -1.0), {}).diagnostics.decision,
            TrajectoryDecision::kRejected);
  EXPECT_EQ(label_trajectory(scripted(2.5, {0.8, 0.0}, -1.0), {}).diagnostics.decision,
            TrajectoryDecision::kRejected);
}

TEST(LabelGeneratorTest, AStandingPersonGivesNothingAtIterationZeroButPositivesOnClassifierOdds) {
  const TrajectoryLabels first = label_trajectory(scripted(5.0, {0.0, 0.0}, -1.0), {});
  EXPECT_EQ(first.diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_EQ(first.diagnostics.reason, DecisionReason::kNotHumanMotion);
  EXPECT_TRUE(first.samples.empty());
  const TrajectoryLabels later = label_trajectory(scripted(5.0, {0.0, 0.0}, 0.8), {});
  EXPECT_EQ(later.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(later.diagnostics.reason, DecisionReason::kProbability);
  EXPECT_GT(later.diagnostics.probability, 0.99);
  EXPECT_EQ(later.samples.size(), 51u);
}

TEST(LabelGeneratorTest, AWalkingSpeedTrolleyPassesAtIterationZeroAndIsVetoedByTheClassifier) {
  // The paper's known weakness: motion alone cannot tell a trolley from a person.
  const TrajectoryLabels first = label_trajectory(scripted(8.0, {0.7, 0.0}, -1.0), {});
  EXPECT_EQ(first.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_FALSE(first.samples.empty());
  const TrajectoryLabels later = label_trajectory(scripted(8.0, {0.7, 0.0}, 0.1), {});
  EXPECT_EQ(later.diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_EQ(later.diagnostics.reason, DecisionReason::kVetoed);
  EXPECT_TRUE(later.samples.empty());
  // An undecided classifier (0.5: odds 1) does not veto a person-like motion.
  const TrajectoryLabels unsure = label_trajectory(scripted(8.0, {0.7, 0.0}, 0.5), {});
  EXPECT_EQ(unsure.diagnostics.reason, DecisionReason::kMotionNotVetoed);
}

TEST(LabelGeneratorTest, ClutterGivesNoPositivesAndNegativesOnlyWithTheNExpert) {
  const Track clutter = scripted(5.0, {0.0, 0.0}, -1.0);
  EXPECT_TRUE(label_trajectory(clutter, {}).samples.empty());
  EXPECT_TRUE(label_trajectory(scripted(5.0, {0.0, 0.0}, 0.05), {}).samples.empty());
  LabelGeneratorOptions o;
  o.static_expert.enabled = true;
  const TrajectoryLabels l = label_trajectory(clutter, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kStatic);
  ASSERT_EQ(l.samples.size(), 51u);
  EXPECT_EQ(l.samples[0].label, -1);
  EXPECT_EQ(l.samples[0].source_id, 1000u);  // the cluster id
  // A static but classifier-confirmed person is not turned into negatives.
  EXPECT_EQ(label_trajectory(scripted(5.0, {0.0, 0.0}, 0.9), o).diagnostics.decision, TrajectoryDecision::kHuman);
}

TEST(LabelGeneratorTest, TrajectoryProbabilityIsEquationsOneToThree) {
  Track t = scripted(0.2, {0.0, 0.0}, 0.0);  // three detections
  t.history[0].probability = 0.8;
  t.history[1].probability = 0.6;
  t.history[2].probability = 0.3;
  const double odds = (0.8 / 0.2) * (0.6 / 0.4) * (0.3 / 0.7);
  const TrajectoryLabels l = label_trajectory(t, {});
  EXPECT_EQ(l.diagnostics.probabilities_used, 3u);
  EXPECT_NEAR(l.diagnostics.probability, odds / (1.0 + odds), 1e-12);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);  // 0.72 >= 0.7 (Eq. 4)
  // P = 1 and P = 0 are clamped: odds 99 and 1/99, no infinities.
  t.history[0].probability = 1.0;
  t.history[1].probability = 0.0;
  t.history[2].probability = 1.0;
  const TrajectoryLabels c = label_trajectory(t, {});
  EXPECT_NEAR(c.diagnostics.probability, 0.99, 1e-12);
  // Repeated cluster ids give one sample each.
  t.history[1].cluster_id = t.history[0].cluster_id;
  EXPECT_EQ(label_trajectory(t, {}).samples.size(), 2u);
}

// A trajectory seen by the 3D LiDAR and the leg detector.
Track with_legs(double probability_3d) {
  Track t = scripted(3.0, {0.0, 0.0}, probability_3d);
  const Track legs = scripted(3.0, {0.0, 0.0}, -1.0, DetectorId::kLegs2d);
  t.history.insert(t.history.end(), legs.history.begin(), legs.history.end());
  return t;
}

TEST(LabelGeneratorTest, MultisensorModesNeedAStaticDetectorAndThenTheOdds) {
  LabelGeneratorOptions o;
  o.mode = LabelMode::k3dPlus2d;
  const TrajectoryLabels first = label_trajectory(with_legs(-1.0), o);
  EXPECT_EQ(first.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(first.diagnostics.reason, DecisionReason::kStaticDetector);
  EXPECT_EQ(first.samples.size(), 31u);  // the 3D clusters only
  EXPECT_EQ(first.diagnostics.detections[static_cast<std::size_t>(DetectorId::kLegs2d)], 31u);
  // Legs get the paper's fixed 0.5 (odds 1): P is the 3D classifier's odds.
  const TrajectoryLabels later = label_trajectory(with_legs(0.6), o);
  EXPECT_EQ(later.diagnostics.probabilities_used, 62u);
  EXPECT_EQ(later.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(label_trajectory(with_legs(0.3), o).diagnostics.reason, DecisionReason::kLowProbability);
  // Never seen by a static detector of the mode: rejected, however it moves.
  EXPECT_EQ(label_trajectory(scripted(6.0, {0.8, 0.0}, -1.0), o).diagnostics.reason,
            DecisionReason::kNoStaticDetection);
  o.mode = LabelMode::k3dPlusRgbd;  // the legs do not count here
  EXPECT_EQ(label_trajectory(with_legs(-1.0), o).diagnostics.reason, DecisionReason::kNoStaticDetection);
  o.mode = LabelMode::kAll;
  EXPECT_EQ(label_trajectory(with_legs(-1.0), o).diagnostics.decision, TrajectoryDecision::kHuman);
  // A leg detector with its own probability (identity transform) enters the product.
  o.detectors[static_cast<std::size_t>(DetectorId::kLegs2d)].transform = ProbabilityTransform::kIdentity;
  Track t = with_legs(0.5);
  for (auto& h : t.history) {
    if (h.detector == DetectorId::kLegs2d) h.probability = 0.2;
  }
  EXPECT_EQ(label_trajectory(t, o).diagnostics.reason, DecisionReason::kLowProbability);
}

// End to end: the tracker's finished trajectory of a walker becomes positives.
TEST(LabelGeneratorTest, AFinishedTrackerTrajectoryOfAWalkerBecomesPositives) {
  Tracker tracker;  // defaults: UKF, 3D polar
  for (int i = 0; i <= 60; ++i) {
    DetectionFrame f;
    f.stamp_ns = kT0 + i * 100 * kNsPerMs;
    Detection d;
    d.position_m = {3.0 + 0.08 * i, 2.0};
    d.cluster_id = 1 + static_cast<std::uint64_t>(i);
    d.features = std::make_shared<const FeatureVector>();
    f.detections.push_back(d);
    tracker.process(f);
  }
  tracker.finish_all();
  const std::vector<FinishedTrack> done = tracker.take_finished();
  ASSERT_EQ(done.size(), 1u);
  const TrajectoryLabels l = label_trajectory(done[0].track, {});
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(l.samples.size(), 61u);
  EXPECT_NEAR(l.diagnostics.motion.mean_speed_mps, 0.8, 0.15);
}

TEST(LabelGeneratorTest, VolumeFilterRejectsAreNegatives) {
  FeatureVector f{};
  f[3] = 2.5f;
  const Sample s = volume_filter_negative(f, kT0, 42);
  EXPECT_EQ(s.label, -1);
  EXPECT_EQ(s.source_id, 42u);
  EXPECT_EQ(s.features[3], 2.5f);
  EXPECT_EQ(s.stamp_ns, kT0);
}

}  // namespace
}  // namespace motl
