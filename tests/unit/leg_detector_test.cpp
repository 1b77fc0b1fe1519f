// The leg detector: legs -> people by pairing, the mount transform, the frame it hands on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "leg_test_scan.hpp"
#include "motl/core/leg_detector.hpp"

namespace motl {
namespace {

using test::Circle;
using test::kPi;

// A hand-made classifier: two stumps on the fitted radius. Segments of radius <= 0.15 m get
// P = 1 from both, radius in (0.15, 0.3] P = 0.5, anything larger (walls) 0. Independent of
// training, so these tests check the detector alone.
std::shared_ptr<const LegForest> radius_forest() {
  LegForestData d;
  d.depth = 1;
  d.tree_count = 2;
  d.feature = {static_cast<std::uint8_t>(kLegRadius), static_cast<std::uint8_t>(kLegRadius)};
  d.threshold = {0.15f, 0.3f};
  d.vote = {1, 0, 1, 0};
  return std::make_shared<const LegForest>(d);
}

// A person standing at `at_m` (sensor frame): two shins of radius 0.06 m, `gap_m` apart across
// the line of sight.
std::vector<Circle> person(const Eigen::Vector2d& at_m, double gap_m = 0.25) {
  const Eigen::Vector2d across = Eigen::Vector2d(-at_m.y(), at_m.x()).normalized() * (gap_m / 2.0);
  return {{at_m + across, 0.06}, {at_m - across, 0.06}};
}

std::vector<Circle> join(std::vector<Circle> a, const std::vector<Circle>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(LegDetectorTest, PairsTwoLegsIntoOnePersonAtTheirMidpoint) {
  LegDetector detector(radius_forest(), LaserMount{});
  const LaserScan scan = test::render(person({2.0, 0.0}), {{{4.0, -1.0}, {4.0, 1.0}}});
  const DetectionFrame frame = detector.detect(scan);
  EXPECT_EQ(frame.detector, DetectorId::kLegs2d);
  EXPECT_EQ(frame.stamp_ns, scan.stamp_ns());
  ASSERT_EQ(frame.detections.size(), 1u);
  const Detection& d = frame.detections[0];
  EXPECT_EQ(d.detector, DetectorId::kLegs2d);
  EXPECT_EQ(d.stamp_ns, scan.stamp_ns());
  EXPECT_DOUBLE_EQ(d.probability, 1.0);
  // The legs' points are their front arcs, a few cm nearer than the centres.
  EXPECT_NEAR(d.position_m.y(), 0.0, 0.01);
  EXPECT_NEAR(d.position_m.x(), 2.0 - 0.04, 0.03);
  // Exactly the midpoint of the two legs' means; the wall pieces are no legs.
  int legs = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const LegSegment& s : detector.classified()) {
    if (s.person == 0) {
      ++legs;
      sum += s.robot_m;
    } else {
      EXPECT_EQ(s.probability, 0.0);
    }
  }
  EXPECT_EQ(legs, 2);
  EXPECT_NEAR((d.position_m - sum / 2.0).norm(), 0.0, 1e-12);
  EXPECT_EQ(detector.classified().size(), detector.segments().size());
  EXPECT_EQ(detector.features().size(), detector.segments().size());
}

TEST(LegDetectorTest, KeepsTwoDistantPeopleApart) {
  LegDetector detector(radius_forest(), LaserMount{});
  const DetectionFrame frame = detector.detect(test::render(join(person({2.0, 1.2}), person({2.0, -1.2}))));
  ASSERT_EQ(frame.detections.size(), 2u);
  std::vector<double> ys = {frame.detections[0].position_m.y(), frame.detections[1].position_m.y()};
  std::sort(ys.begin(), ys.end());
  EXPECT_NEAR(ys[0], -1.2, 0.05);
  EXPECT_NEAR(ys[1], 1.2, 0.05);
}

TEST(LegDetectorTest, LegsFartherApartThanTheSeparationAreNoPair) {
  LegDetectorOptions options;
  options.leg_pair_separation_m = 0.4;
  options.lone_leg_people = false;
  LegDetector detector(radius_forest(), LaserMount{}, options);
  EXPECT_EQ(detector.detect(test::render(person({2.0, 0.0}, 0.3))).detections.size(), 1u);
  EXPECT_EQ(detector.detect(test::render(person({2.0, 0.0}, 0.6))).detections.size(), 0u);
  options.lone_leg_people = true;  // then each is a person of its own
  LegDetector lone(radius_forest(), LaserMount{}, options);
  EXPECT_EQ(lone.detect(test::render(person({2.0, 0.0}, 0.6))).detections.size(), 2u);
}

TEST(LegDetectorTest, PairsTheClosestLegsFirst) {
  // A, B, C in a row: A–B 0.9 m, B–C 0.3 m. All three pairs are within 1 m; the closest (B, C)
  // is taken and A is left alone. (The original's pairLegs never updates its closest distance:
  // it would take whichever pair under 1 m it met last.)
  const std::vector<Eigen::Vector2d> legs = {{0.0, 0.0}, {0.9, 0.0}, {1.2, 0.0}};
  const auto pairs = pair_legs(legs, 1.0);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], (std::pair<std::uint32_t, std::uint32_t>{1, 2}));
  // Four legs, two people side by side: the two tight pairs, not the middle two.
  const std::vector<Eigen::Vector2d> four = {{0.0, 0.0}, {0.2, 0.0}, {0.7, 0.0}, {0.9, 0.0}};
  const auto two = pair_legs(four, 1.0);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], (std::pair<std::uint32_t, std::uint32_t>{0, 1}));
  EXPECT_EQ(two[1], (std::pair<std::uint32_t, std::uint32_t>{2, 3}));
  EXPECT_TRUE(pair_legs({}, 1.0).empty());
  EXPECT_TRUE(pair_legs({{0.0, 0.0}}, 1.0).empty());
}

TEST(LegDetectorTest, LoneConfidentLegMakesAPersonUnlessPairsOnly) {
  // One shin of radius 0.06 (P = 1) and a post of radius 0.2 (P = 0.5), 3 m apart.
  const LaserScan scan = test::render({{{2.0, 1.5}, 0.06}, {{2.0, -1.5}, 0.2}});
  LegDetectorOptions options;
  options.lone_leg_people = false;
  LegDetector pairs_only(radius_forest(), LaserMount{}, options);
  EXPECT_TRUE(pairs_only.detect(scan).detections.empty());
  options.lone_leg_people = true;
  LegDetector lone(radius_forest(), LaserMount{}, options);
  const DetectionFrame frame = lone.detect(scan);
  ASSERT_EQ(frame.detections.size(), 1u);  // the post's 0.5 is below lone_leg_min_probability
  EXPECT_LT((frame.detections[0].position_m - Eigen::Vector2d(2.0, 1.5)).norm(), 0.06);  // its front arc
  EXPECT_DOUBLE_EQ(frame.detections[0].probability, 1.0);
  options.lone_leg_min_probability = 0.5;
  const DetectionFrame both = LegDetector(radius_forest(), LaserMount{}, options).detect(scan);
  ASSERT_EQ(both.detections.size(), 2u);
  // Lone legs in scan order: the post (to the right, y < 0) first, with P(leg)².
  EXPECT_LT(both.detections[0].position_m.y(), 0.0);
  EXPECT_DOUBLE_EQ(both.detections[0].probability, 0.25);
  EXPECT_DOUBLE_EQ(both.detections[1].probability, 1.0);
}

TEST(LegDetectorTest, PersonProbabilityIsTheProductOfItsLegs) {
  // Legs of radius 0.2 (P = 0.5 each): a pair of 0.25, kept when 0.5 passes leg_min_probability.
  const LaserScan scan = test::render({{{3.0, 0.25}, 0.2}, {{3.0, -0.25}, 0.2}});
  const DetectionFrame frame = LegDetector(radius_forest(), LaserMount{}).detect(scan);
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_DOUBLE_EQ(frame.detections[0].probability, 0.25);
  LegDetectorOptions strict;
  strict.leg_min_probability = 0.6;
  EXPECT_TRUE(LegDetector(radius_forest(), LaserMount{}, strict).detect(scan).detections.empty());
}

TEST(LegDetectorTest, MountMovesDetectionsIntoTheRobotFrame) {
  const LaserScan scan = test::render(person({2.0, 0.0}));
  const DetectionFrame in_sensor = LegDetector(radius_forest(), LaserMount{}).detect(scan);
  ASSERT_EQ(in_sensor.detections.size(), 1u);
  const Eigen::Vector2d p = in_sensor.detections[0].position_m;
  // Sensor 0.5 m ahead of and 0.2 m right of the base centre, looking left (yaw 90°).
  const LaserMount mount{0.5, -0.2, 0.3, kPi / 2.0};
  LegDetector detector(radius_forest(), mount);
  const DetectionFrame frame = detector.detect(scan);
  ASSERT_EQ(frame.detections.size(), 1u);
  const Eigen::Vector2d q = frame.detections[0].position_m;
  EXPECT_NEAR(q.x(), 0.5 - p.y(), 1e-9);
  EXPECT_NEAR(q.y(), -0.2 + p.x(), 1e-9);
  EXPECT_NEAR(q.x(), 0.5, 0.01);  // 2 m to the robot's left of the sensor
  EXPECT_NEAR(q.y(), 1.76, 0.03);
  for (const LegSegment& s : detector.classified()) {
    EXPECT_NEAR((s.robot_m - (Eigen::Rotation2Dd(kPi / 2.0) * s.sensor_m + Eigen::Vector2d(0.5, -0.2))).norm(), 0.0,
                1e-12);
  }
}

TEST(LegDetectorTest, EmptyAndBrokenScansGiveEmptyFrames) {
  LegDetector detector(radius_forest(), LaserMount{});
  EXPECT_TRUE(detector.detect(LaserScan{}).detections.empty());
  EXPECT_TRUE(detector.detect(test::empty_scan()).detections.empty());  // all NaN
  LaserScan inf = test::empty_scan();
  std::fill(inf.range_m.begin(), inf.range_m.end(), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(detector.detect(inf).detections.empty());
  // After an empty scan the detector still works.
  EXPECT_EQ(detector.detect(test::render(person({2.0, 0.0}))).detections.size(), 1u);
}

TEST(LegDetectorTest, RefusesMissingClassifierAndBadOptions) {
  EXPECT_THROW(LegDetector(nullptr, LaserMount{}), std::invalid_argument);
  LegDetectorOptions bad;
  bad.leg_min_probability = 1.5;
  EXPECT_THROW(LegDetector(radius_forest(), LaserMount{}, bad), std::invalid_argument);
  bad = LegDetectorOptions{};
  bad.leg_pair_separation_m = 0.0;
  EXPECT_THROW(LegDetector(radius_forest(), LaserMount{}, bad), std::invalid_argument);
  bad = LegDetectorOptions{};
  bad.segmentation.connection_threshold_m = -1.0;
  EXPECT_THROW(LegDetector(radius_forest(), LaserMount{}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace motl
