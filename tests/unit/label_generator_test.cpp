// The label generator on scripted trajectories: Eq. 1–4, the 3D-only P-expert with the
// classifier's veto, the N-expert, and the multisensor modes.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "motl/core/cluster_features.hpp"
#include "motl/core/label_generator.hpp"
#include "motl/core/tracker.hpp"

namespace motl {
namespace {

constexpr TimeNs kT0 = 1767268800LL * kNsPerS;

// The paper's rules (README "The learning loop" names where MOTL's defaults differ): most tests
// here check those, the tests at the end check MOTL's.
LabelGeneratorOptions paper() {
  LabelGeneratorOptions o;
  o.evidence = EvidenceRule::kSum;
  o.require_motion = false;
  o.static_expert.enabled = false;
  o.sampling.interval_s = 0.0;
  o.sampling.max_samples = 0;
  o.human.min_extent_m = 0.0;
  o.human.min_height_m = 0.0;
  o.human.positives_min_side_m = 0.0;
  o.human.positives_off_static_map = false;
  o.human.positives_min_thickness_m = 0.0;
  o.human.positives_below_top_beam = false;
  o.min_static_detections = 1;
  o.min_static_share = 0.0;
  return o;
}

LabelGeneratorOptions paper_multisensor() {
  LabelGeneratorOptions o = paper();
  o.mode = LabelMode::k3dPlus2d;
  return o;
}

// A track observed at 10 Hz for `duration_s`, moving at `velocity` from (3, 0); every 3D
// detection is a distinct cluster 1.7 m tall carrying `probability` (negative: no classifier yet).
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
      // A body: its points 0.1 m (RMS) from their best vertical plane (positives_min_thickness_m).
      (*f)[kFeatCovariance] = 0.01f;
      (*f)[kFeatCovariance + 3] = 0.04f;
      o.features = f;
      // A person's cluster: its top reached adult height (HumanExpertOptions::positives_reach_height).
      o.box.min_m = Eigen::Vector3f(-0.25f, -0.25f, 0.2f);
      o.box.max_m = Eigen::Vector3f(0.25f, 0.25f, 1.7f);
    }
    t.history.push_back(o);
  }
  return t;
}

TEST(LabelGeneratorTest, AWalkingPersonGivesOnePositivePerCluster) {
  const Track t = scripted(6.0, {0.8, 0.0}, -1.0);  // 4.8 m at 0.8 m/s, iteration 0
  const TrajectoryLabels l = label_trajectory(t, paper());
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
  EXPECT_EQ(label_trajectory(scripted(6.0, {c, c}, -1.0), paper()).diagnostics.decision, TrajectoryDecision::kHuman);
  // A person walking along x at 1.5 m/s passes; running (2.5 m/s) and too short (2 m) do not.
  EXPECT_EQ(label_trajectory(scripted(6.0, {1.5, 0.0}, -1.0), paper()).diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(label_trajectory(scripted(8.0, {2.5, 0.0}, -1.0), paper()).diagnostics.decision,
            TrajectoryDecision::kRejected);
  EXPECT_EQ(label_trajectory(scripted(2.5, {0.8, 0.0}, -1.0), paper()).diagnostics.decision,
            TrajectoryDecision::kRejected);
}

TEST(LabelGeneratorTest, AStandingPersonGivesNothingAtIterationZeroButPositivesOnClassifierOdds) {
  const TrajectoryLabels first = label_trajectory(scripted(5.0, {0.0, 0.0}, -1.0), paper());
  EXPECT_EQ(first.diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_EQ(first.diagnostics.reason, DecisionReason::kNotHumanMotion);
  EXPECT_TRUE(first.samples.empty());
  const TrajectoryLabels later = label_trajectory(scripted(5.0, {0.0, 0.0}, 0.8), paper());
  EXPECT_EQ(later.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(later.diagnostics.reason, DecisionReason::kProbability);
  EXPECT_GT(later.diagnostics.probability, 0.99);
  EXPECT_EQ(later.samples.size(), 51u);
}

TEST(LabelGeneratorTest, AWalkingSpeedTrolleyPassesAtIterationZeroAndIsVetoedByTheClassifier) {
  // The paper's known weakness: motion alone cannot tell a trolley from a person.
  const TrajectoryLabels first = label_trajectory(scripted(8.0, {0.7, 0.0}, -1.0), paper());
  EXPECT_EQ(first.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_FALSE(first.samples.empty());
  const TrajectoryLabels later = label_trajectory(scripted(8.0, {0.7, 0.0}, 0.1), paper());
  EXPECT_EQ(later.diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_EQ(later.diagnostics.reason, DecisionReason::kVetoed);
  EXPECT_TRUE(later.samples.empty());
  // An undecided classifier (0.5: odds 1) does not veto a person-like motion.
  const TrajectoryLabels unsure = label_trajectory(scripted(8.0, {0.7, 0.0}, 0.5), paper());
  EXPECT_EQ(unsure.diagnostics.reason, DecisionReason::kMotionNotVetoed);
}

TEST(LabelGeneratorTest, ClutterGivesNoPositivesAndNegativesOnlyWithTheNExpert) {
  const Track clutter = scripted(5.0, {0.0, 0.0}, -1.0);
  EXPECT_TRUE(label_trajectory(clutter, paper()).samples.empty());
  EXPECT_TRUE(label_trajectory(scripted(5.0, {0.0, 0.0}, 0.05), paper()).samples.empty());
  LabelGeneratorOptions o = paper();
  o.static_expert.enabled = true;
  // Never at iteration 0: to the motion test a sitter and a bench look alike.
  EXPECT_TRUE(label_trajectory(clutter, o).samples.empty());
  // Once the classifier rejects it, a static trajectory gives (human-sized) negatives.
  const TrajectoryLabels l = label_trajectory(scripted(5.0, {0.0, 0.0}, 0.05), o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kStatic);
  ASSERT_EQ(l.samples.size(), 51u);
  EXPECT_EQ(l.samples[0].label, -1);
  EXPECT_EQ(l.samples[0].source_id, 1000u);  // the cluster id
  // A static but classifier-confirmed person is not turned into negatives, nor one the
  // classifier is unsure of.
  EXPECT_EQ(label_trajectory(scripted(5.0, {0.0, 0.0}, 0.9), o).diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_TRUE(label_trajectory(scripted(5.0, {0.0, 0.0}, 0.45), o).samples.empty());
}

TEST(LabelGeneratorTest, TrajectoryProbabilityIsEquationsOneToThree) {
  Track t = scripted(0.2, {0.0, 0.0}, 0.0);  // three detections
  t.history[0].probability = 0.8;
  t.history[1].probability = 0.6;
  t.history[2].probability = 0.3;
  const double odds = (0.8 / 0.2) * (0.6 / 0.4) * (0.3 / 0.7);
  const TrajectoryLabels l = label_trajectory(t, paper());
  EXPECT_EQ(l.diagnostics.probabilities_used, 3u);
  EXPECT_NEAR(l.diagnostics.probability, odds / (1.0 + odds), 1e-12);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);  // 0.72 >= 0.7 (Eq. 4)
  // P = 1 and P = 0 are clamped: odds 99 and 1/99, no infinities.
  t.history[0].probability = 1.0;
  t.history[1].probability = 0.0;
  t.history[2].probability = 1.0;
  const TrajectoryLabels c = label_trajectory(t, paper());
  EXPECT_NEAR(c.diagnostics.probability, 0.99, 1e-12);
  // Repeated cluster ids give one sample each.
  t.history[1].cluster_id = t.history[0].cluster_id;
  EXPECT_EQ(label_trajectory(t, paper()).samples.size(), 2u);
}

// A trajectory seen by the 3D LiDAR and the leg detector.
Track with_legs(double probability_3d) {
  Track t = scripted(3.0, {0.0, 0.0}, probability_3d);
  const Track legs = scripted(3.0, {0.0, 0.0}, -1.0, DetectorId::kLegs2d);
  t.history.insert(t.history.end(), legs.history.begin(), legs.history.end());
  return t;
}

TEST(LabelGeneratorTest, MultisensorModesNeedAStaticDetectorAndThenTheOdds) {
  LabelGeneratorOptions o = paper();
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
  const TrajectoryLabels l = label_trajectory(done[0].track, paper());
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

// MOTL's defaults (README "The learning loop").

// A bench: the tracker's filtered positions jitter by a few centimetres a frame and its filtered
// speeds are ~0.3 m/s, as measured on the simulated atrium.
Track jittery_static(double duration_s, double probability) {
  Track t = scripted(duration_s, {0.0, 0.0}, probability);
  for (std::size_t i = 0; i < t.history.size(); ++i) {
    const double a = 2.399963 * static_cast<double>(i);  // golden-angle walk around the spot
    t.history[i].filtered_position_m += 0.05 * Eigen::Vector2d(std::cos(a), std::sin(a));
    t.history[i].filtered_velocity_mps = 0.32 * Eigen::Vector2d(-std::sin(a), std::cos(a));
  }
  return t;
}

TEST(LabelGeneratorTest, MeanEvidenceDoesNotLetALongTrajectoryWinByItsLength) {
  // 60 s of a bench the classifier scores 0.56 a frame: the paper's product reaches P ~ 1.
  LabelGeneratorOptions o = paper();
  o.human.min_extent_m = 1.0;  // (the paper's P-expert would also pass the bench's jitter)
  const Track bench = jittery_static(60.0, 0.56);
  EXPECT_GT(label_trajectory(bench, o).diagnostics.probability, 0.999);
  EXPECT_EQ(label_trajectory(bench, o).diagnostics.decision, TrajectoryDecision::kHuman);
  o.evidence = EvidenceRule::kMean;
  const TrajectoryLabels l = label_trajectory(bench, o);
  EXPECT_NEAR(l.diagnostics.probability, 0.56, 1e-9);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kRejected);
  // A person the classifier is sure of stays human however short.
  EXPECT_EQ(label_trajectory(jittery_static(1.0, 0.9), o).diagnostics.decision, TrajectoryDecision::kHuman);
}

TEST(LabelGeneratorTest, TheMotionTestStaysOnAfterIterationZeroIn3dOnlyMode) {
  const LabelGeneratorOptions o;  // MOTL's defaults
  // Static and classifier-confirmed: not a positive in 3D-only mode (motion is the only
  // independent evidence it has).
  EXPECT_EQ(label_trajectory(jittery_static(10.0, 0.95), o).diagnostics.decision, TrajectoryDecision::kRejected);
  // A walker still is, unless vetoed.
  EXPECT_EQ(label_trajectory(scripted(6.0, {0.9, 0.0}, 0.6), o).diagnostics.reason,
            DecisionReason::kMotionNotVetoed);
  EXPECT_EQ(label_trajectory(scripted(6.0, {0.9, 0.0}, 0.1), o).diagnostics.reason, DecisionReason::kVetoed);
  LabelGeneratorOptions p = o;
  p.require_motion = false;
  EXPECT_EQ(label_trajectory(jittery_static(10.0, 0.95), p).diagnostics.reason, DecisionReason::kProbability);
}

TEST(LabelGeneratorTest, AFewStrayLegDetectionsDoNotMakeATrolleyAPerson) {
  LabelGeneratorOptions o;
  o.mode = LabelMode::k3dPlus2d;
  Track trolley = scripted(10.0, {0.7, 0.0}, -1.0);  // 101 3D detections
  for (int k = 0; k < 6; ++k) {  // its pusher's legs, now and then
    TrackObservation legs = trolley.history[static_cast<std::size_t>(k * 15)];
    legs.detector = DetectorId::kLegs2d;
    legs.features.reset();
    legs.cluster_id = 0;
    trolley.history.push_back(legs);
  }
  EXPECT_EQ(label_trajectory(trolley, o).diagnostics.reason, DecisionReason::kNoStaticDetection);
  EXPECT_EQ(label_trajectory(trolley, paper_multisensor()).diagnostics.reason, DecisionReason::kStaticDetector);
  // A person the leg detector follows is one.
  EXPECT_EQ(label_trajectory(with_legs(-1.0), o).diagnostics.reason, DecisionReason::kStaticDetector);
}

TEST(LabelGeneratorTest, TheJitterOfAStandingObjectIsNotAWalk) {
  const Track bench = jittery_static(30.0, -1.0);
  // The paper's P-expert: path 3 m+ at 0.3 m/s, a "person".
  EXPECT_EQ(label_trajectory(bench, paper()).diagnostics.reason, DecisionReason::kMotion);
  // With the extent test it goes nowhere, so it is not.
  EXPECT_EQ(label_trajectory(bench, LabelGeneratorOptions{}).diagnostics.reason, DecisionReason::kNotHumanMotion);
  EXPECT_EQ(label_trajectory(scripted(6.0, {0.8, 0.0}, -1.0), LabelGeneratorOptions{}).diagnostics.reason,
            DecisionReason::kMotion);
}

TEST(LabelGeneratorTest, TheNExpertFiresOnWhatTheTrackerReportsForStaticClutter) {
  const LabelGeneratorOptions o;
  const TrajectoryLabels bench = label_trajectory(jittery_static(20.0, 0.1), o);
  EXPECT_LT(bench.diagnostics.motion.extent_m, 0.06);
  EXPECT_GT(bench.diagnostics.motion.path_length_m, 5.0);  // the old path bound (0.2 m) never held
  EXPECT_EQ(bench.diagnostics.decision, TrajectoryDecision::kStatic);
  EXPECT_FALSE(bench.samples.empty());
  // Too short, or moving, is not static.
  EXPECT_NE(label_trajectory(jittery_static(2.0, 0.1), o).diagnostics.decision, TrajectoryDecision::kStatic);
  EXPECT_NE(label_trajectory(scripted(10.0, {0.4, 0.0}, 0.1), o).diagnostics.decision, TrajectoryDecision::kStatic);
  // Seen by the leg detector: not a negative, whatever the 3D classifier says.
  LabelGeneratorOptions m = o;
  m.mode = LabelMode::k3dPlus2d;
  Track t = jittery_static(20.0, 0.1);
  const Track legs = scripted(20.0, {0.0, 0.0}, -1.0, DetectorId::kLegs2d);
  t.history.insert(t.history.end(), legs.history.begin(), legs.history.end());
  EXPECT_NE(label_trajectory(t, m).diagnostics.decision, TrajectoryDecision::kStatic);
}

TEST(LabelGeneratorTest, ATrajectoryGivesAtMostOneSampleASecondAndABoundedNumber) {
  LabelGeneratorOptions o;
  const TrajectoryLabels walk = label_trajectory(scripted(12.0, {0.8, 0.0}, -1.0), o);  // 121 clusters
  ASSERT_EQ(walk.diagnostics.clusters, 121u);
  ASSERT_EQ(walk.samples.size(), 13u);  // t = 0, 1, ..., 12 s
  for (std::size_t i = 1; i < walk.samples.size(); ++i)
    EXPECT_GE(walk.samples[i].stamp_ns - walk.samples[i - 1].stamp_ns, kNsPerS);
  EXPECT_EQ(walk.diagnostics.samples, 13u);
  o.sampling.max_samples = 5;
  const TrajectoryLabels capped = label_trajectory(scripted(12.0, {0.8, 0.0}, -1.0), o);
  ASSERT_EQ(capped.samples.size(), 5u);
  EXPECT_EQ(capped.samples.front().stamp_ns, kT0);  // spread over the whole trajectory
  EXPECT_GE(capped.samples.back().stamp_ns, kT0 + 9 * kNsPerS);
  o.sampling = {0.0, 0};
  EXPECT_EQ(label_trajectory(scripted(12.0, {0.8, 0.0}, -1.0), o).samples.size(), 121u);
}

// The VLP-16 at 0.85 m on the robot's centre (the atrium's mount, less its 0.1 m forward).
HumanExpertOptions vlp16_at_85cm() {
  HumanExpertOptions h;
  h.sensor_z_m = 0.85;
  return h;
}

Box3 box_with_top(double top_m) {
  Box3 b;
  b.min_m = Eigen::Vector3f(-0.25f, -0.25f, 0.2f);
  b.max_m = Eigen::Vector3f(0.25f, 0.25f, static_cast<float>(top_m));
  return b;
}

TEST(LabelGeneratorTest, TheBeamAboveAClustersTopTellsWhetherItCanBeAsTallAsAnAdult) {
  const HumanExpertOptions h = vlp16_at_85cm();
  const Eigen::Vector2d at5(5.0, 0.0);
  // A trolley's top (1.0 m) at 5 m is hit by the +1 degree beam; the +3 degree beam passes at
  // 0.85 + 5 tan 3° = 1.11 m, well under 1.5 − 0.05: provably shorter than an adult.
  EXPECT_EQ(provably_short(box_with_top(1.0), at5, h), 1);
  // A 1.7 m person: the top beam is +9° (1.64 m), the next +11° passes at 1.82 m: may be tall.
  EXPECT_EQ(provably_short(box_with_top(1.64), at5, h), 0);
  // A scrubber's seat back (1.35 m) hit by +5° (1.29 m): the next, +7°, passes at 1.46 m, not
  // below 1.45: the beams cannot tell it from an adult at this range.
  EXPECT_EQ(provably_short(box_with_top(1.287), at5, h), 0);
  // The same object at 10 m: +1° hits it at 1.02 m, +3° passes at 1.37 m: provably short.
  EXPECT_EQ(provably_short(box_with_top(1.02), Eigen::Vector2d(0.0, -10.0), h), 1);
  // No beam above the top (+15° is the highest), no box height, at the sensor, or off: no say.
  EXPECT_EQ(provably_short(box_with_top(0.85 + 2.0 * std::tan(15.0 * 3.14159265358979 / 180.0)),
                           Eigen::Vector2d(2.0, 0.0), h), -1);
  EXPECT_EQ(provably_short(Box3{}, at5, h), -1);
  EXPECT_EQ(provably_short(box_with_top(1.0), Eigen::Vector2d(0.1, 0.1), h), -1);
  HumanExpertOptions off = h;
  off.min_height_m = 0.0;
  EXPECT_EQ(provably_short(box_with_top(1.0), at5, off), -1);
  // The sensor's place counts: 5 m from a sensor 1 m forward is 6 m from the robot's centre.
  HumanExpertOptions forward = h;
  forward.sensor_x_m = 1.0;
  EXPECT_EQ(provably_short(box_with_top(1.0), Eigen::Vector2d(6.0, 0.0), forward), 1);
}

// A walk at 1 m/s from 5 m in front of the robot whose clusters all have `top_m`.
Track walk_with_top(double top_m) {
  Track t = scripted(6.0, {0.0, 1.0}, -1.0);
  for (TrackObservation& o : t.history) {
    o.position_robot_m = Eigen::Vector2d(5.0, o.filtered_position_m.y());
    o.box = box_with_top(top_m);
  }
  return t;
}

TEST(LabelGeneratorTest, SomethingPushedAtWalkingSpeedButShorterThanAnAdultIsNoPerson) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  const TrajectoryLabels trolley = label_trajectory(walk_with_top(1.0), o);
  EXPECT_EQ(trolley.diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_EQ(trolley.diagnostics.reason, DecisionReason::kTooShort);
  EXPECT_GT(trolley.diagnostics.motion.height_frames, 50u);
  EXPECT_GT(trolley.diagnostics.motion.short_share(), 0.9);
  EXPECT_TRUE(trolley.samples.empty());  // a sitter is as short: no negatives from short frames
  const TrajectoryLabels person = label_trajectory(walk_with_top(1.64), o);
  EXPECT_EQ(person.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(person.diagnostics.reason, DecisionReason::kMotion);
  EXPECT_EQ(person.diagnostics.motion.short_frames, 0u);
  // With a classifier the short walk is still no person, and says why.
  Track classified = walk_with_top(1.0);
  for (TrackObservation& obs : classified.history) obs.probability = 0.9;
  EXPECT_EQ(label_trajectory(classified, o).diagnostics.reason, DecisionReason::kTooShort);
  // The paper's P-expert (the test off) takes the trolley for a person.
  o.human.min_height_m = 0.0;
  EXPECT_EQ(label_trajectory(walk_with_top(1.0), o).diagnostics.decision, TrajectoryDecision::kHuman);
}

TEST(LabelGeneratorTest, AReturnFromTheBeamAboveAClustersTopMakesItAFrameOfStructure) {
  const HumanExpertOptions h = vlp16_at_85cm();
  const Eigen::Vector2d at5(5.0, 0.0);
  // Top 1.82 m at 5 m is the +11° beam; +13° passes 0.18 m higher.
  EXPECT_TRUE(structure_above(box_with_top(1.822), at5, 0.18f, h));
  EXPECT_TRUE(structure_above(box_with_top(1.822), at5, 0.25f, h));   // within 1.5 steps
  EXPECT_FALSE(structure_above(box_with_top(1.822), at5, 0.5f, h));   // several beams higher: a ceiling
  EXPECT_FALSE(structure_above(box_with_top(1.822), at5, std::numeric_limits<float>::infinity(), h));
  EXPECT_FALSE(structure_above(Box3{}, at5, 0.1f, h));
  // At 15 m the beams are 0.5 m apart at that height: a 0.6 m gap is still the next beam.
  EXPECT_TRUE(structure_above(box_with_top(0.85 + 15.0 * std::tan(3.0 * 3.14159265358979 / 180.0)),
                              Eigen::Vector2d(15.0, 0.0), 0.6f, h));
}

TEST(LabelGeneratorTest, AWallFragmentSlidingWithTheRobotIsNoPersonButOneUnderACeilingIs) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  auto walk_with_gap = [](float gap) {
    Track t = walk_with_top(1.82);
    for (TrackObservation& obs : t.history) obs.above_gap_m = gap;
    return t;
  };
  const TrajectoryLabels wall = label_trajectory(walk_with_gap(0.05f), o);
  EXPECT_EQ(wall.diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_EQ(wall.diagnostics.reason, DecisionReason::kStructure);
  EXPECT_GT(wall.diagnostics.motion.structure_share(), 0.9);
  const TrajectoryLabels under_ceiling = label_trajectory(walk_with_gap(1.0f), o);
  EXPECT_EQ(under_ceiling.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(under_ceiling.diagnostics.motion.structure_frames, 0u);
  // A few frames under a beam that hits a sign or a door frame over the walk do not decide.
  Track door = walk_with_gap(std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < 5; ++i) door.history[i].above_gap_m = 0.05f;
  EXPECT_EQ(label_trajectory(door, o).diagnostics.decision, TrajectoryDecision::kHuman);
  o.human.max_structure_share = 0.0;
  EXPECT_EQ(label_trajectory(walk_with_gap(0.05f), o).diagnostics.decision, TrajectoryDecision::kHuman);
}

TEST(LabelGeneratorTest, AWallFragmentGivesItsStructureFramesAsPacedNegatives) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.human.structure_as_negatives = true;
  // A fragment sliding along a wall whose first 20 frames (2 s) had nothing right above them:
  // rejected as structure, and only the frames with structure above become negatives.
  Track wall = walk_with_top(1.82);
  for (std::size_t i = 0; i < wall.history.size(); ++i) {
    wall.history[i].above_gap_m = i < 20 ? std::numeric_limits<float>::infinity() : 0.05f;
  }
  const TrajectoryLabels l = label_trajectory(wall, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kNotHuman);
  EXPECT_EQ(l.diagnostics.reason, DecisionReason::kStructure);
  EXPECT_STREQ(to_string(l.diagnostics.decision), "not_human");
  ASSERT_FALSE(l.samples.empty());
  for (const Sample& s : l.samples) {
    EXPECT_EQ(s.label, -1);
    EXPECT_TRUE(s.from_trajectory);
    EXPECT_GE(s.stamp_ns, kT0 + 2 * kNsPerS);  // none from the frames without structure
    EXPECT_EQ(s.source_id, s.cluster_id);
  }
  // Paced like positives: one a second over the 4 s of structure frames.
  EXPECT_EQ(l.samples.size(), 5u);
  EXPECT_EQ(l.diagnostics.samples, l.samples.size());
  // A person's positives come from its trajectory too.
  const TrajectoryLabels person = label_trajectory(walk_with_top(1.64), o);
  ASSERT_FALSE(person.samples.empty());
  EXPECT_TRUE(person.samples.front().from_trajectory);
  // Neither a short mover (a sitter is as short as a trolley) nor one rejected for its motion.
  EXPECT_TRUE(label_trajectory(walk_with_top(1.0), o).samples.empty());
  Track slow = walk_with_top(1.82);
  for (TrackObservation& obs : slow.history) {
    obs.filtered_velocity_mps = Eigen::Vector2d(0.0, 0.1);
    obs.above_gap_m = 0.05f;
  }
  const TrajectoryLabels s = label_trajectory(slow, o);
  EXPECT_EQ(s.diagnostics.reason, DecisionReason::kNotHumanMotion);
  EXPECT_TRUE(s.samples.empty());
  // Off: the fragment gives nothing.
  o.human.structure_as_negatives = false;
  EXPECT_EQ(label_trajectory(wall, o).diagnostics.decision, TrajectoryDecision::kRejected);
  EXPECT_TRUE(label_trajectory(wall, o).samples.empty());
}

// The multisensor modes leave out the same frames: `t` with a leg detector's detections along
// the same walk, and `o` set to 3d+2d mode taking one static detection as enough, is human and
// gives `positives` positives. Returns that trajectory.
Track expect_positives_in_3d_plus_2d(const Track& t, LabelGeneratorOptions& o, std::size_t positives) {
  o.mode = LabelMode::k3dPlus2d;
  o.min_static_detections = 1;
  o.min_static_share = 0.0;
  Track seen = t;
  const Track legs = scripted(6.0, {0.0, 1.0}, -1.0, DetectorId::kLegs2d);
  seen.history.insert(seen.history.end(), legs.history.begin(), legs.history.end());
  const TrajectoryLabels labels = label_trajectory(seen, o);
  EXPECT_EQ(labels.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(labels.samples.size(), positives);
  return seen;
}

TEST(LabelGeneratorTest, PositivesComeOnlyFromFramesWhoseClusterReachedAdultHeight) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.sampling = {0.0, 0};  // every cluster
  // A person at 5 m whose head the beams hit in every other frame; in the others the top beam
  // on it hit the shoulders (1.40 m) and the next passed over the head (undecided, not short).
  Track t = walk_with_top(1.64);
  for (std::size_t i = 0; i < t.history.size(); i += 2) t.history[i].box = box_with_top(1.40);
  const TrajectoryLabels l = label_trajectory(t, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(l.diagnostics.clusters, t.history.size());
  ASSERT_EQ(l.samples.size(), t.history.size() / 2);  // the 30 frames that reached 1.45 m
  for (const Sample& s : l.samples) EXPECT_EQ((s.stamp_ns - kT0) / (100 * kNsPerMs) % 2, 1);
  // A trolley merged with its pusher reaches it; alone it never does (and is too short anyway).
  // Off, or with the height test off: every frame.
  o.human.positives_reach_height = false;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  o.human.positives_reach_height = true;
  o.human.min_height_m = 0.0;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  // In the multisensor modes too: a leg detector's trajectory takes a sitter's bench or a
  // pusher's trolley as its 3D cluster just as a mover's does.
  o.human.min_height_m = 1.5;
  const Track seen = expect_positives_in_3d_plus_2d(t, o, t.history.size() / 2);
  o.human.positives_reach_height = false;
  EXPECT_EQ(label_trajectory(seen, o).samples.size(), t.history.size());
}

TEST(LabelGeneratorTest, PositivesLeaveOutFramesWithStructureRightAbove) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.sampling = {0.0, 0};  // every cluster
  // A person at 5 m who passes under a shelf for 5 of 61 frames: too few for the structure
  // test to reject the track (8% < 20%), but those clusters are half shelf.
  Track t = walk_with_top(1.64);
  for (std::size_t i = 10; i < 15; ++i) t.history[i].above_gap_m = 0.05f;
  const TrajectoryLabels l = label_trajectory(t, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  EXPECT_EQ(l.diagnostics.motion.structure_frames, 5u);
  ASSERT_EQ(l.samples.size(), t.history.size() - 5);
  for (const Sample& s : l.samples) {
    const auto frame = (s.stamp_ns - kT0) / (100 * kNsPerMs);
    EXPECT_TRUE(frame < 10 || frame >= 15) << frame;
  }
  // Off, or with the structure test off: every frame.
  o.human.positives_without_structure = false;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  o.human.positives_without_structure = true;
  o.human.max_structure_share = 0.0;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  // In the multisensor modes too.
  o.human.max_structure_share = 0.2;
  const Track seen = expect_positives_in_3d_plus_2d(t, o, t.history.size() - 5);
  o.human.positives_without_structure = false;
  EXPECT_EQ(label_trajectory(seen, o).samples.size(), t.history.size());
}

TEST(LabelGeneratorTest, PositivesLeaveOutClustersThatAreThinOnEitherSide) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.sampling = {0.0, 0};  // every cluster
  // A person at 5 m who stops facing the robot for 6 of 61 frames: their box along the line of
  // sight is 0.12 m (x) in 3 frames and 0.199 m in 3, which only the volume filter's thin side
  // passes. One frame is thin across (y) instead.
  Track t = walk_with_top(1.64);
  for (std::size_t i = 20; i < 26; ++i) t.history[i].box.max_m.x() = t.history[i].box.min_m.x() + (i < 23 ? 0.12f : 0.199f);
  t.history[40].box.max_m.y() = t.history[40].box.min_m.y() + 0.15f;
  const TrajectoryLabels l = label_trajectory(t, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  ASSERT_EQ(l.samples.size(), t.history.size() - 7);
  for (const Sample& s : l.samples) {
    const auto frame = (s.stamp_ns - kT0) / (100 * kNsPerMs);
    EXPECT_TRUE((frame < 20 || frame >= 26) && frame != 40) << frame;
  }
  // Exactly the bound is kept; 0 keeps every frame.
  for (std::size_t i = 20; i < 26; ++i) t.history[i].box.max_m.x() = t.history[i].box.min_m.x() + 0.25f;
  t.history[40].box.max_m.y() = t.history[40].box.min_m.y() + 0.25f;
  o.human.positives_min_side_m = 0.25;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  o.human.positives_min_side_m = 0.26;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size() - 7);
  o.human.positives_min_side_m = 0.0;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  // A NaN side is not a full one.
  o.human.positives_min_side_m = 0.2;
  t.history[5].box.max_m.y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size() - 1);
  // In the multisensor modes too.
  expect_positives_in_3d_plus_2d(t, o, t.history.size() - 1);
}

TEST(LabelGeneratorTest, PositivesLeaveOutClustersOnTheStaticMap) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.sampling = {0.0, 0};  // every cluster
  // A walker whose track took a wall fragment on the static map for 4 frames.
  Track t = walk_with_top(1.64);
  for (std::size_t i = 30; i < 34; ++i) t.history[i].on_static_structure = true;
  const TrajectoryLabels l = label_trajectory(t, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  ASSERT_EQ(l.samples.size(), t.history.size() - 4);
  for (const Sample& s : l.samples) {
    const auto frame = (s.stamp_ns - kT0) / (100 * kNsPerMs);
    EXPECT_TRUE(frame < 30 || frame >= 34) << frame;
  }
  o.human.positives_off_static_map = false;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  // In the multisensor modes too.
  o.human.positives_off_static_map = true;
  expect_positives_in_3d_plus_2d(t, o, t.history.size() - 4);
}

// The tracker keeps what the label rules need of each 3D detection.
TEST(LabelGeneratorTest, TheTrackerKeepsEachClustersBoxStructureGapAndStaticFlag) {
  Tracker tracker;
  for (int i = 0; i <= 20; ++i) {
    DetectionFrame f;
    f.stamp_ns = kT0 + i * 100 * kNsPerMs;
    Detection d;
    d.position_m = {3.0 + 0.08 * i, 2.0};
    d.cluster_id = 1 + static_cast<std::uint64_t>(i);
    d.features = std::make_shared<const FeatureVector>();
    d.box = box_with_top(1.5 + 0.01 * i);
    d.above_gap_m = 0.1f * static_cast<float>(i);
    d.on_static_structure = i % 3 == 0;
    f.detections.push_back(d);
    tracker.process(f);
  }
  tracker.finish_all();
  const std::vector<FinishedTrack> done = tracker.take_finished();
  ASSERT_EQ(done.size(), 1u);
  ASSERT_EQ(done[0].track.history.size(), 21u);
  for (const TrackObservation& h : done[0].track.history) {
    const int i = static_cast<int>(h.cluster_id) - 1;
    EXPECT_FLOAT_EQ(h.box.max_m.z(), static_cast<float>(1.5 + 0.01 * i));
    EXPECT_FLOAT_EQ(h.above_gap_m, 0.1f * static_cast<float>(i));
    EXPECT_EQ(h.on_static_structure, i % 3 == 0) << i;
  }
}

TEST(LabelGeneratorTest, PositivesLeaveOutFlatClusters) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.sampling = {0.0, 0};  // every cluster
  // A person's clusters spread 8 cm (RMS) around their best vertical plane; for 5 frames the
  // track followed a wall fragment, 1 cm from one, and for 2 a 3 cm one (the bound: kept).
  FeatureVector body{}, wall{}, edge{};
  body[kFeatCovariance] = 0.08f * 0.08f;
  body[kFeatCovariance + 3] = 0.2f * 0.2f;
  wall[kFeatCovariance] = 0.3f * 0.3f;
  wall[kFeatCovariance + 3] = 0.01f * 0.01f;
  edge[kFeatCovariance] = 0.03125f * 0.03125f;  // exact in binary
  edge[kFeatCovariance + 3] = 0.3f * 0.3f;
  Track t = walk_with_top(1.64);
  for (std::size_t i = 0; i < t.history.size(); ++i) {
    const FeatureVector& f = i >= 10 && i < 15 ? wall : i >= 40 && i < 42 ? edge : body;
    t.history[i].features = std::make_shared<const FeatureVector>(f);
  }
  const TrajectoryLabels l = label_trajectory(t, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  ASSERT_EQ(l.samples.size(), t.history.size() - 5);
  for (const Sample& s : l.samples) EXPECT_GE(s.features[kFeatCovariance + 3], 0.03f * 0.03f);
  o.human.positives_min_thickness_m = 0.03125;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size() - 5);
  o.human.positives_min_thickness_m = 0.032;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size() - 7);
  o.human.positives_min_thickness_m = 0.0;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  // In the multisensor modes too.
  o.human.positives_min_thickness_m = 0.03;
  expect_positives_in_3d_plus_2d(t, o, t.history.size() - 5);
}

TEST(LabelGeneratorTest, PositivesLeaveOutFramesWhoseTopTheHighestBeamHit) {
  LabelGeneratorOptions o;
  o.human = vlp16_at_85cm();
  o.human.positives_below_top_beam = true;  // off by default
  o.sampling = {0.0, 0};  // every cluster
  // A walker at 5 m, but for frames 0–9 at 2.5 m, where the +15° beam (the highest) passes at
  // 0.85 + 2.5 tan 15° = 1.52 m and cuts the cluster's top there; in frames 10–14 at 3.5 m the
  // +13° beam hit the top at 1.66 m, with the +15° beam above it.
  const double tan15 = std::tan(15.0 * 3.14159265358979 / 180.0);
  const double tan13 = std::tan(13.0 * 3.14159265358979 / 180.0);
  Track t = walk_with_top(1.64);
  for (std::size_t i = 0; i < 15; ++i) {
    const bool close = i < 10;
    t.history[i].position_robot_m = Eigen::Vector2d(close ? 2.5 : 3.5, 0.0);
    t.history[i].box = box_with_top(close ? 0.85 + 2.5 * tan15 : 0.85 + 3.5 * tan13);
  }
  const TrajectoryLabels l = label_trajectory(t, o);
  EXPECT_EQ(l.diagnostics.decision, TrajectoryDecision::kHuman);
  ASSERT_EQ(l.samples.size(), t.history.size() - 10);
  for (const Sample& s : l.samples) EXPECT_GE((s.stamp_ns - kT0) / (100 * kNsPerMs), 10);
  // With a higher field of view the same tops have a beam above them; without the beams' model
  // (min_height_m 0) the rule has no say.
  const HumanExpertOptions vlp16 = o.human;
  o.human.beam_max_deg = 17.0;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  o.human = vlp16;
  o.human.min_height_m = 0.0;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  o.human = vlp16;
  o.human.positives_below_top_beam = false;
  EXPECT_EQ(label_trajectory(t, o).samples.size(), t.history.size());
  // In the multisensor modes too.
  o.human.positives_below_top_beam = true;
  expect_positives_in_3d_plus_2d(t, o, t.history.size() - 10);
}

}  // namespace
}  // namespace motl
