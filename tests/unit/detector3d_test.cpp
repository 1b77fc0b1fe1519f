// Height filter, volume filter and the composed 3D detection stage.

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "labelled_revolutions.hpp"
#include "motl/core/detector3d.hpp"

namespace motl {
namespace {

LidarPoint point(float x, float y, float z, std::uint8_t intensity = 50) {
  LidarPoint p;
  p.x_m = x;
  p.y_m = y;
  p.z_m = z;
  p.distance_m = std::sqrt(x * x + y * y + z * z);
  p.intensity = intensity;
  return p;
}

TEST(HeightFilterTest, KeepsTheRobotFrameBandInclusiveAndDropsTheRest) {
  HeightFilterOptions options;
  options.sensor_to_robot = Eigen::Isometry3f(Eigen::Translation3f(0.0f, 0.0f, 1.0f));
  options.z_min_m = 0.25f;
  options.z_max_m = 2.0f;
  Revolution rev;
  rev.points = {point(5, 0, -0.75f),  // z_robot = 0.25: kept (edge)
                point(5, 0, -0.76f),  // below: floor
                point(5, 0, 1.0f),    // z_robot = 2.0: kept (edge)
                point(5, 0, 1.01f),   // ceiling
                point(0.3f, 0, 0),    // the robot itself
                point(40.5f, 0, 0),   // beyond 40 m
                point(std::numeric_limits<float>::quiet_NaN(), 0, 0),
                point(3, 4, 0, 77)};  // kept
  FilteredCloud out;
  filter_height(rev, options, out);
  EXPECT_EQ(out.index, (std::vector<std::uint32_t>{0, 2, 7}));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FLOAT_EQ(out.robot_m[2].z(), 1.0f);
  EXPECT_FLOAT_EQ(out.sensor_m[2].z(), 0.0f);
  EXPECT_FLOAT_EQ(out.range_m[2], 5.0f);
  EXPECT_EQ(out.intensity[2], 77);
}

TEST(HeightFilterTest, APitchedMountIsUndoneBeforeTheCut) {
  HeightFilterOptions options;
  // Pitched down 10° (REP-103: positive pitch about y tilts x down), 0.8 m up.
  options.sensor_to_robot = Eigen::Translation3f(0.0f, 0.0f, 0.8f) *
                            Eigen::AngleAxisf(10.0f * 3.14159265f / 180.0f, Eigen::Vector3f::UnitY());
  Revolution rev;
  // Straight ahead in the sensor frame at 10 m is 1.74 m below the sensor in the robot frame.
  rev.points = {point(10, 0, 0), point(10, 0, 1.8f)};
  FilteredCloud out;
  filter_height(rev, options, out);
  EXPECT_EQ(out.index, (std::vector<std::uint32_t>{1}));
}

TEST(HeightFilterTest, TheLowBandUnderTheCutIsKeptApartAndTheFloorIsNot) {
  HeightFilterOptions options;  // 0.8 m mount, cut at 0.2 m, low band 0.15 m: [0.05, 0.2)
  Revolution rev;
  rev.points = {point(4, 0, -0.58f),    // z_robot 0.22: kept
                point(4, 0, -0.7f, 9),  // 0.1: the low band
                point(4, 0, -0.74f),   // 0.06: the low band
                point(4, 0, -0.76f),   // 0.04: floor
                point(4, 0, -0.8f)};   // 0: floor
  FilteredCloud out;
  filter_height(rev, options, out);
  EXPECT_EQ(out.index, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(out.low_index, (std::vector<std::uint32_t>{1, 2}));
  ASSERT_EQ(out.low_robot_m.size(), 2u);
  EXPECT_NEAR(out.low_robot_m[0].z(), 0.1f, 1e-5f);
  EXPECT_EQ(out.low_intensity[0], 9);
  EXPECT_NEAR(out.low_range_m[0], std::sqrt(16.0f + 0.49f), 1e-5f);
  options.low_band_m = 0.0f;
  filter_height(rev, options, out);
  EXPECT_TRUE(out.low_index.empty());
}

TEST(VolumeFilterTest, BoundsAreInclusiveOnEveryAxis) {
  const VolumeFilterOptions options;
  const auto box = [](float w, float d, float h) {
    Box3 b;
    b.min_m = {1.0f, 1.0f, 0.0f};
    b.max_m = b.min_m + Eigen::Vector3f(w, d, h);
    return b;
  };
  // Sizes made exact by construction: 0.25 + 1.0 etc. would round; use min at 0.
  const auto exact = [](float w, float d, float h) {
    Box3 b;
    b.max_m = {w, d, h};
    return b;
  };
  EXPECT_TRUE(is_human_sized(exact(0.2f, 0.2f, 0.2f), options));
  EXPECT_TRUE(is_human_sized(exact(1.0f, 1.0f, 2.0f), options));
  EXPECT_TRUE(is_human_sized(box(0.5f, 0.4f, 1.7f), options));
  EXPECT_FALSE(is_human_sized(exact(std::nextafter(0.2f, 0.0f), 0.5f, 1.0f), options));
  EXPECT_FALSE(is_human_sized(exact(0.5f, std::nextafter(1.0f, 2.0f), 1.0f), options));
  EXPECT_FALSE(is_human_sized(exact(0.5f, 0.5f, std::nextafter(2.0f, 3.0f)), options));
  EXPECT_FALSE(is_human_sized(exact(0.5f, 0.5f, 0.1f), options));
  VolumeFilterOptions tall;
  tall.max_height_m = 2.5f;
  EXPECT_TRUE(is_human_sized(exact(0.5f, 0.5f, 2.3f), tall));
}

TEST(VolumeFilterTest, OneSideAlongTheLineOfSightMayBeThinOnlyWhenAsked) {
  // A box of w x d x h (x, y, z) centred at (cx, cy) in the robot frame.
  const auto at = [](float cx, float cy, float w, float d, float h) {
    Box3 b;
    b.min_m = {cx - w / 2, cy - d / 2, 0.0f};
    b.max_m = {cx + w / 2, cy + d / 2, h};
    return b;
  };
  VolumeFilterOptions paper;
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.12f, 0.45f, 1.7f), paper)) << "the paper's filter has no thin side";
  VolumeFilterOptions thin;
  thin.min_thin_side_m = 0.1f;
  // Ahead (line of sight along x) and to the side (along y), thin along the line of sight.
  EXPECT_TRUE(is_human_sized(at(4.0f, 1.0f, 0.12f, 0.45f, 1.7f), thin));
  EXPECT_TRUE(is_human_sized(at(-1.0f, -4.0f, 0.45f, 0.12f, 1.7f), thin));
  VolumeFilterOptions eighth = thin;
  eighth.min_thin_side_m = 0.125f;
  Box3 exact;  // sides exact in binary: 0.125 x 0.25
  exact.min_m = {-4.125f, -0.125f, 0.0f};
  exact.max_m = {-4.0f, 0.125f, 1.7f};
  eighth.min_depth_m = 0.25f;
  EXPECT_TRUE(is_human_sized(exact, eighth)) << "bounds inclusive";
  exact.min_m.x() = std::nextafter(-4.125f, 0.0f);
  EXPECT_FALSE(is_human_sized(exact, eighth));
  // Thin across the line of sight: a wall seen along a corridor.
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.45f, 0.12f, 1.7f), thin));
  EXPECT_FALSE(is_human_sized(at(1.0f, 4.0f, 0.12f, 0.45f, 1.7f), thin));
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.12f, 0.15f, 1.7f), thin)) << "at most one side thin";
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.09f, 0.45f, 1.7f), thin));
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.12f, 1.1f, 1.7f), thin)) << "the maxima still hold";
  VolumeFilterOptions shoulders = thin;
  shoulders.thin_max_across_m = 0.6f;
  EXPECT_TRUE(is_human_sized(at(4.0f, 1.0f, 0.12f, 0.55f, 1.7f), shoulders));
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.12f, 0.7f, 1.7f), shoulders)) << "wider than shoulders: a wall";
  EXPECT_TRUE(is_human_sized(at(4.0f, 1.0f, 0.3f, 0.7f, 1.7f), shoulders)) << "not thin: the paper's bounds";
  EXPECT_FALSE(is_human_sized(at(4.0f, 1.0f, 0.12f, 0.45f, 0.1f), thin));
  const float nan = std::nanf("");
  for (const Box3& b : {at(4.0f, 1.0f, nan, 0.45f, 1.7f), at(4.0f, 1.0f, 0.45f, nan, 1.7f),
                        at(4.0f, 1.0f, 0.45f, 0.45f, nan), at(nan, nan, 0.12f, 0.45f, 1.7f)}) {
    EXPECT_FALSE(is_human_sized(b, thin));
    EXPECT_FALSE(is_human_sized(b, paper));
  }
}

TEST(VolumeFilterTest, BoundingBoxIsTheMinAndMaxOfThePoints) {
  const std::vector<Eigen::Vector3f> pts{{1, 2, 3}, {-1, 5, 0}, {0, 0, 4}};
  const Box3 b = bounding_box(pts.data(), pts.size());
  EXPECT_EQ(b.min_m, Eigen::Vector3f(-1, 0, 0));
  EXPECT_EQ(b.max_m, Eigen::Vector3f(1, 5, 4));
  EXPECT_EQ(bounding_box(pts.data(), 0).size_m(), Eigen::Vector3f::Zero());
}

// A revolution holding a person-like half cylinder at (4, 1) and a 6 m wall at x = 8.5 m (all of
// it in the 8-11 m ring), sensor frame with the default 0.8 m mount, after 30 floor points.
Revolution person_and_wall() {
  Revolution rev;
  for (int k = 0; k < 30; ++k) rev.points.push_back(point(2.0f + 0.1f * static_cast<float>(k), -2.0f, -0.8f));  // floor
  for (int r = 0; r < 16; ++r) {
    const float z = -0.5f + 0.1f * static_cast<float>(r);  // robot z 0.3 .. 1.8
    for (int k = 0; k < 12; ++k) {
      const float a = 3.14159265f * (0.5f + static_cast<float>(k) / 11.0f);  // the near half
      rev.points.push_back(point(4.0f + 0.25f * std::cos(a + 1.5707963f), 1.0f + 0.25f * std::sin(a + 1.5707963f), z, 30));
    }
    for (int k = 0; k < 60; ++k) rev.points.push_back(point(8.5f, -3.0f + 0.1f * static_cast<float>(k), z, 60));
  }
  return rev;
}

TEST(Detector3dTest, FindsThePersonAsHumanSizedAndTheWallAsNot) {
  const Revolution rev = person_and_wall();
  Detector3d detector;
  const std::vector<Cluster3d>& clusters = detector.detect(rev);
  ASSERT_EQ(clusters.size(), 2u);
  // Canonical order: the person's points come first in the revolution.
  const Cluster3d& person = clusters[0];
  const Cluster3d& wall = clusters[1];
  EXPECT_TRUE(person.human_sized);
  EXPECT_FALSE(wall.human_sized);
  EXPECT_EQ(person.point_indices.size(), 16u * 12u);
  EXPECT_EQ(wall.point_indices.size(), 16u * 60u);
  EXPECT_EQ(person.point_indices.front(), 30u);  // after the floor points
  EXPECT_TRUE(std::is_sorted(person.point_indices.begin(), person.point_indices.end()));
  for (const std::uint32_t i : person.point_indices) EXPECT_EQ(rev.points[i].intensity, 30);
  // Robot frame: z shifted by the 0.8 m mount.
  EXPECT_NEAR(person.box.min_m.z(), 0.3f, 1e-5);
  EXPECT_NEAR(person.box.max_m.z(), 1.8f, 1e-5);
  EXPECT_NEAR(person.centroid_m.y(), 1.0f, 0.25f);
  EXPECT_NEAR(person.centroid_m.z(), 1.05f, 1e-5);
  EXPECT_EQ(person.features[kFeatNumPoints], 192.0f);
  EXPECT_FLOAT_EQ(person.features[kFeatIntensityMean], 30.0f);
  EXPECT_NEAR(wall.box.size_m().y(), 5.9f, 1e-4);
}

TEST(HeightFilterTest, ThePointsJustAboveTheCutAreKeptApart) {
  HeightFilterOptions options;
  options.sensor_to_robot = Eigen::Isometry3f(Eigen::Translation3f(0.0f, 0.0f, 1.0f));
  options.z_max_m = 2.0f;
  options.above_band_m = 0.5f;
  Revolution rev;
  rev.points = {point(5, 0, 1.2f),    // z_robot = 2.2: above, kept apart
                point(5, 1, 1.5f),    // 2.5: the band's edge, kept apart
                point(5, 2, 1.6f),    // 2.6: over the band
                point(5, 0, 0.5f)};   // 1.5: a filtered point
  FilteredCloud out;
  filter_height(rev, options, out);
  EXPECT_EQ(out.index, (std::vector<std::uint32_t>{3}));
  ASSERT_EQ(out.above_m.size(), 2u);
  EXPECT_FLOAT_EQ(out.above_m[0].z(), 2.2f);
  EXPECT_FLOAT_EQ(out.above_m[1].y(), 1.0f);
  options.above_band_m = 0.0f;
  filter_height(rev, options, out);
  EXPECT_TRUE(out.above_m.empty());
}

// A block of points 0.4 m wide (y) and 0.3 m deep (x) at (x, y), from robot z 0.3 m up to `top`
// (the default mount is 0.8 m up), 0.1 m apart.
void add_column(Revolution& rev, float x, float y, float top) {
  const int rows = static_cast<int>(std::lround((top - 0.3f) / 0.1f));
  for (int r = 0; r <= rows; ++r) {
    for (int i = 0; i <= 4; ++i) {
      for (int j = 0; j <= 3; ++j) {
        rev.points.push_back(point(x + 0.1f * static_cast<float>(j), y - 0.2f + 0.1f * static_cast<float>(i),
                                   0.3f + 0.1f * static_cast<float>(r) - 0.8f));
      }
    }
  }
}

TEST(Detector3dTest, AClusterKnowsHowFarAboveItsTopTheNextReturnOverItIs) {
  Revolution rev;
  add_column(rev, 5.0f, -3.0f, 1.7f);  // a person, nothing above
  add_column(rev, 5.0f, 0.0f, 1.7f);   // a person under a ceiling at 2.8 m
  rev.points.push_back(point(5.0f, 0.05f, 2.0f));
  add_column(rev, 5.0f, 3.0f, 1.9f);   // a pillar's fragment, going on up
  rev.points.push_back(point(5.0f, 3.0f, 2.15f - 0.8f));
  rev.points.push_back(point(5.0f, 3.1f, 2.6f - 0.8f));
  Detection3dOptions options;
  options.segmentation = Segmentation::kAdaptive;
  Detector3d detector(options);
  const std::vector<Cluster3d>& clusters = detector.detect(rev);
  ASSERT_EQ(clusters.size(), 3u);
  for (const Cluster3d& c : clusters) ASSERT_TRUE(c.human_sized);
  EXPECT_TRUE(std::isinf(clusters[0].above_gap_m));
  EXPECT_NEAR(clusters[1].above_gap_m, 2.8f - 1.7f, 1e-4);
  EXPECT_NEAR(clusters[2].above_gap_m, 2.15f - 1.9f, 1e-4);
  // Without the band nothing is looked at.
  options.height.above_band_m = 0.0f;
  Detector3d blind(options);
  for (const Cluster3d& c : blind.detect(rev)) EXPECT_TRUE(std::isinf(c.above_gap_m));
}

TEST(Detector3dTest, ReusingTheDetectorGivesTheSameResultAsAFreshOne) {
  const Revolution rev = person_and_wall();
  Revolution empty;
  Detector3d detector;
  detector.detect(rev);
  EXPECT_TRUE(detector.detect(empty).empty());
  const std::vector<Cluster3d> again = detector.detect(rev);
  const std::vector<Cluster3d> fresh = detect_clusters(rev, Detection3dOptions{});
  ASSERT_EQ(again.size(), fresh.size());
  for (std::size_t k = 0; k < again.size(); ++k) {
    EXPECT_EQ(again[k].point_indices, fresh[k].point_indices);
    EXPECT_EQ(again[k].features, fresh[k].features);
  }
}

TEST(Detector3dTest, AtriumPeopleAreFoundAsHumanSizedClusters) {
  auto source = tools::render_scene(tools::default_scene_path("atrium"), 1, 1.0);
  Detection3dOptions options;
  options.height.sensor_to_robot = Eigen::Translation3f(0.1f, 0.0f, 0.85f);
  Detector3d detector(options);
  tools::LabelledRevolution labelled;
  std::size_t person_clusters = 0, human_sized_person_clusters = 0;
  while (source->next(labelled)) {
    for (const Cluster3d& c : detector.detect(labelled.revolution)) {
      std::size_t on_person = 0;
      for (const std::uint32_t i : c.point_indices) on_person += labelled.object_class[i] == sim::ObjectClass::kPerson;
      if (2 * on_person > c.point_indices.size() && c.point_indices.size() >= 20) {
        ++person_clusters;
        human_sized_person_clusters += c.human_sized;
      }
    }
  }
  EXPECT_GT(person_clusters, 10u);
  // Most well-seen people pass the volume filter (groups and partial views may not).
  EXPECT_GT(2 * human_sized_person_clusters, person_clusters);
}

}  // namespace
}  // namespace motl
