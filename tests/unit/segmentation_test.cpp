// The separated segmentation (README "3D detection"): the head split, the static map, and the
// two together in Detector3d, on hand-built clouds and on a rendered scene.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "cluster_truth.hpp"
#include "labelled_revolutions.hpp"
#include "motl/core/detector3d.hpp"
#include "motl/core/person_split.hpp"
#include "motl/core/static_map.hpp"
#include "motl/daemon/perception_stages.hpp"

namespace motl {
namespace {

constexpr float kSensorZ = 0.8f;  // Detection3dOptions' default mount
constexpr double kPi = 3.14159265358979;

// Robot-frame surface points of simple shapes, as a dense sensor would see them.
struct Cloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> owner;  // which shape
  void cylinder(int id, float cx, float cy, float r, float z0, float z1) {
    for (float z = z0; z <= z1 + 1e-4f; z += 0.05f) {
      for (int a = 0; a < 24; ++a) {
        const double t = 2.0 * kPi * a / 24;
        add(id, cx + r * static_cast<float>(std::cos(t)), cy + r * static_cast<float>(std::sin(t)), z);
      }
    }
  }
  void box(int id, float x0, float x1, float y0, float y1, float z0, float z1) {
    for (float z = z0; z <= z1 + 1e-4f; z += 0.05f) {
      for (float x = x0; x <= x1 + 1e-4f; x += 0.05f) {
        for (float y = y0; y <= y1 + 1e-4f; y += 0.05f) {
          const bool surface = z > z1 - 0.03f || x < x0 + 0.03f || x > x1 - 0.03f || y < y0 + 0.03f || y > y1 - 0.03f;
          if (surface) add(id, x, y, z);
        }
      }
    }
  }
  // A standing person: torso and legs, head on top (top at `height`).
  void person(int id, float cx, float cy, float height = 1.75f) {
    cylinder(id, cx, cy, 0.18f, 0.25f, height - 0.3f);
    cylinder(id, cx, cy, 0.09f, height - 0.25f, height);
  }
  // What the sensor at the origin sees of a standing person at (cx, cy): the near third of each
  // cylinder, 0.09 m deep along the ray.
  void seen_head_on(int id, float cx, float cy, float height = 1.75f) {
    const double toward = std::atan2(-cy, -cx);
    for (float z = 0.25f; z <= height + 1e-4f; z += 0.05f) {
      const float r = z > height - 0.27f ? 0.09f : 0.18f;
      for (int a = -4; a <= 4; ++a) {
        const double t = toward + kPi / 3 * a / 4;
        add(id, cx + r * static_cast<float>(std::cos(t)), cy + r * static_cast<float>(std::sin(t)), z);
      }
    }
  }
  // A person seated facing -y at seat height 0.45 m: torso over the seat, shins in front.
  void sitter(int id, float cx, float cy) {
    cylinder(id, cx, cy, 0.16f, 0.5f, 0.95f);
    cylinder(id, cx, cy, 0.08f, 1.0f, 1.2f);
    box(id, cx - 0.15f, cx + 0.15f, cy - 0.45f, cy - 0.1f, 0.52f, 0.62f);  // thighs
    box(id, cx - 0.15f, cx + 0.15f, cy - 0.5f, cy - 0.4f, 0.25f, 0.45f);   // shins
  }
  void add(int id, float x, float y, float z) {
    points.emplace_back(x, y, z);
    owner.push_back(id);
  }
  Revolution revolution(std::uint64_t index) const {
    Revolution r;
    r.index = index;
    r.start_ns = static_cast<TimeNs>(index) * 100 * kNsPerMs;
    r.end_ns = r.start_ns + 99 * kNsPerMs;
    for (const Eigen::Vector3f& p : points) {
      LidarPoint q;
      q.x_m = p.x();
      q.y_m = p.y();
      q.z_m = p.z() - kSensorZ;
      q.distance_m = std::sqrt(q.x_m * q.x_m + q.y_m * q.y_m + q.z_m * q.z_m);
      q.stamp_ns = r.start_ns;
      r.points.push_back(q);
    }
    return r;
  }
};

RevolutionPose standing_robot(const Revolution& r) {
  RevolutionPose pose;
  pose.start_ns = r.start_ns;
  pose.end_ns = r.end_ns;
  return pose;
}

// The clusters holding points of shape `id`, with how many of their points are someone else's.
struct Hit {
  std::size_t own = 0, foreign = 0;
  bool human_sized = false;
};
std::vector<Hit> clusters_of(const std::vector<Cluster3d>& clusters, const Cloud& cloud, int id) {
  std::vector<Hit> out;
  for (const Cluster3d& c : clusters) {
    Hit h;
    for (const std::uint32_t i : c.point_indices) (cloud.owner[i] == id ? h.own : h.foreign)++;
    h.human_sized = c.human_sized;
    if (h.own > 0) out.push_back(h);
  }
  return out;
}

std::size_t points_of(const Cloud& cloud, int id) {
  std::size_t n = 0;
  for (const int o : cloud.owner) n += o == id;
  return n;
}

TEST(PersonSplitterTest, TwoPeopleSideBySideAreTwoParts) {
  Cloud cloud;
  cloud.person(1, 4.0f, 0.0f, 1.75f);
  cloud.person(2, 4.0f, 0.5f, 1.65f);
  PersonSplitter splitter;
  std::vector<std::uint32_t> part;
  const std::size_t parts = splitter.split(cloud.points.data(), cloud.points.size(), VolumeFilterOptions{}, part);
  ASSERT_EQ(parts, 3u);  // two people and an (empty) remainder
  ASSERT_EQ(splitter.heads().size(), 2u);
  for (std::size_t i = 0; i < part.size(); ++i) EXPECT_EQ(part[i], static_cast<std::uint32_t>(cloud.owner[i] - 1));
}

TEST(PersonSplitterTest, OnePersonIsLeftWhole) {
  Cloud cloud;
  cloud.person(1, 3.0f, 1.0f);
  PersonSplitter splitter;
  std::vector<std::uint32_t> part;
  EXPECT_EQ(splitter.split(cloud.points.data(), cloud.points.size(), VolumeFilterOptions{}, part), 1u);
  EXPECT_EQ(splitter.heads().size(), 1u);
}

TEST(PersonSplitterTest, AFlatTopHasNoHead) {
  Cloud cloud;
  cloud.box(1, 5.0f, 8.0f, 0.0f, 0.3f, 0.25f, 2.0f);  // a wall cut by the height filter
  cloud.box(2, 3.0f, 3.8f, 0.0f, 0.8f, 0.2f, 1.2f);  // a desk
  PersonSplitter splitter;
  std::vector<std::uint32_t> part;
  EXPECT_EQ(splitter.split(cloud.points.data(), cloud.points.size(), VolumeFilterOptions{}, part), 1u);
  EXPECT_TRUE(splitter.heads().empty());
}

TEST(PersonSplitterTest, APersonIsCutFromTheTrolleyTheyPush) {
  Cloud cloud;
  cloud.person(1, 4.0f, 0.0f);
  cloud.box(2, 4.25f, 5.25f, -0.3f, 0.3f, 0.3f, 1.0f);  // trolley, handle at the person's hands
  PersonSplitter splitter;
  std::vector<std::uint32_t> part;
  ASSERT_EQ(splitter.split(cloud.points.data(), cloud.points.size(), VolumeFilterOptions{}, part), 2u);
  std::size_t person_in_person = 0, trolley_in_remainder = 0;
  for (std::size_t i = 0; i < part.size(); ++i) {
    person_in_person += cloud.owner[i] == 1 && part[i] == 0;
    trolley_in_remainder += cloud.owner[i] == 2 && part[i] == 1;
  }
  EXPECT_EQ(person_in_person, points_of(cloud, 1));
  // The trolley's end within split_max_radius_m of the head stays with the person.
  EXPECT_GT(trolley_in_remainder, points_of(cloud, 2) * 2 / 3);
}

TEST(SeparatedSegmentationTest, TwoPeopleSideBySideAreTwoClusters) {
  Cloud cloud;
  cloud.person(1, 4.0f, 0.0f, 1.75f);
  cloud.person(2, 4.0f, 0.5f, 1.65f);
  const Revolution rev = cloud.revolution(0);
  Detection3dOptions adaptive;
  adaptive.segmentation = Segmentation::kAdaptive;
  const std::vector<Cluster3d> joined = detect_clusters(rev, adaptive);
  ASSERT_EQ(clusters_of(joined, cloud, 1).size(), 1u);
  EXPECT_GT(clusters_of(joined, cloud, 1)[0].foreign, 0u) << "the paper's clustering joins them";

  const std::vector<Cluster3d> separated = detect_clusters(rev, Detection3dOptions{});
  for (const int id : {1, 2}) {
    const std::vector<Hit> hits = clusters_of(separated, cloud, id);
    ASSERT_EQ(hits.size(), 1u) << id;
    EXPECT_EQ(hits[0].own, points_of(cloud, id));
    EXPECT_EQ(hits[0].foreign, 0u);
    EXPECT_TRUE(hits[0].human_sized);
  }
}

// Below the height filter's cut (0.2 m) a person's shins and feet are in the low band; the
// separated segmentation gives them back to the person's cluster, the paper's does not. The
// floor and a bag on it away from anyone stay out.
TEST(SeparatedSegmentationTest, EachPersonTakesBackTheirFeetFromTheLowBand) {
  Cloud cloud;
  cloud.person(1, 4.0f, 0.0f, 1.75f);
  cloud.cylinder(1, 4.0f, 0.0f, 0.18f, 0.05f, 0.15f);
  cloud.person(2, 4.0f, 0.5f, 1.65f);
  cloud.cylinder(2, 4.0f, 0.5f, 0.18f, 0.05f, 0.15f);
  cloud.box(3, 5.5f, 5.8f, -1.0f, -0.7f, 0.05f, 0.15f);  // a bag 1 m from anyone
  for (float x = 3.0f; x <= 6.0f; x += 0.1f) {
    for (float y = -1.5f; y <= 1.5f; y += 0.1f) cloud.add(4, x, y, 0.0f);  // the floor
  }
  const Revolution rev = cloud.revolution(0);
  std::size_t low[3] = {0, 0, 0};  // the low-band points of person 1, person 2, the bag
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (cloud.owner[i] <= 3 && cloud.points[i].z() < 0.18f) ++low[cloud.owner[i] - 1];
  }
  ASSERT_GT(low[0], 0u);
  ASSERT_GT(low[2], 0u);

  const std::vector<Cluster3d> separated = detect_clusters(rev, Detection3dOptions{});
  for (const int id : {1, 2}) {
    const std::vector<Hit> hits = clusters_of(separated, cloud, id);
    ASSERT_EQ(hits.size(), 1u) << id;
    EXPECT_EQ(hits[0].own, points_of(cloud, id)) << "feet and all";
    EXPECT_EQ(hits[0].foreign, 0u) << "no floor, no bag, not the other's feet";
    EXPECT_TRUE(hits[0].human_sized);
  }
  for (const Cluster3d& c : separated) {
    if (clusters_of({c}, cloud, 1).empty()) continue;
    EXPECT_LT(c.box.min_m.z(), 0.06f) << "the box reaches the feet";
  }
  EXPECT_TRUE(clusters_of(separated, cloud, 3).empty());

  Detection3dOptions off;
  off.height.low_band_m = 0.0f;
  const std::vector<Hit> without = clusters_of(detect_clusters(rev, off), cloud, 1);
  ASSERT_EQ(without.size(), 1u);
  EXPECT_EQ(without[0].own, points_of(cloud, 1) - low[0]);

  Detection3dOptions adaptive;
  adaptive.segmentation = Segmentation::kAdaptive;
  for (const Cluster3d& c : detect_clusters(rev, adaptive)) {
    for (const std::uint32_t i : c.point_indices) EXPECT_GT(cloud.points[i].z(), 0.18f);
  }
}

TEST(SeparatedSegmentationTest, ASitterIsCutFromTheBenchOnceTheBenchIsStatic) {
  Cloud bench;
  bench.box(1, 2.0f, 3.8f, 3.0f, 3.45f, 0.25f, 0.45f);  // seat
  bench.box(1, 2.0f, 3.8f, 3.45f, 3.55f, 0.45f, 0.85f);  // back
  Cloud scene = bench;
  scene.sitter(2, 2.9f, 3.25f);

  Detector3d detector;
  // The bench alone for 10 s: it becomes static.
  for (std::uint64_t k = 0; k < 100; ++k) {
    const Revolution rev = bench.revolution(k);
    const RevolutionPose pose = standing_robot(rev);
    detector.detect(rev, &pose);
  }
  // Then someone sits on it.
  const Revolution rev = scene.revolution(100);
  const RevolutionPose pose = standing_robot(rev);
  std::vector<Hit> hits = clusters_of(detector.detect(rev, &pose), scene, 2);
  ASSERT_FALSE(hits.empty());
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.own > b.own; });
  EXPECT_EQ(hits[0].foreign, 0u) << "no bench points in the sitter's cluster";
  // The thighs lie on the seat, above its top + static_height_margin_m.
  EXPECT_GT(hits[0].own, points_of(scene, 2) * 9 / 10);
  EXPECT_TRUE(hits[0].human_sized);
  EXPECT_GT(detector.static_point_count(), points_of(scene, 1) * 9 / 10);

  // The paper's clustering joins them.
  Detection3dOptions adaptive;
  adaptive.segmentation = Segmentation::kAdaptive;
  const std::vector<Hit> joined = clusters_of(detect_clusters(rev, adaptive), scene, 2);
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_GT(joined[0].foreign, 100u);
  EXPECT_FALSE(joined[0].human_sized);
}

TEST(SeparatedSegmentationTest, AChairOnTheStaticMapIsAStructureNegativeAndItsSitterIsNot) {
  Cloud room;
  room.box(1, 2.0f, 2.45f, 3.0f, 3.45f, 0.25f, 0.45f);    // a chair's seat
  room.box(1, 2.0f, 2.45f, 3.45f, 3.55f, 0.45f, 0.85f);   // and back: human-sized, no head
  room.box(2, 4.0f, 4.45f, -2.0f, -1.55f, 0.25f, 0.45f);  // a second chair, someone will sit on it
  room.box(2, 4.0f, 4.45f, -1.55f, -1.45f, 0.45f, 0.85f);
  Cloud scene = room;
  scene.sitter(3, 4.22f, -1.75f);
  daemon::Detection3dStageOptions options;
  options.structure_negatives_per_revolution = 1;
  options.negatives_per_revolution = 0;
  daemon::Detection3dStage stage(options);
  for (std::uint64_t k = 0; k <= 101; ++k) {  // a robot standing still, 10 Hz odometry
    Odometry o;
    o.stamp_ns = static_cast<TimeNs>(k) * 100 * kNsPerMs;
    stage.add_odometry(o);
  }
  daemon::Detection3dOutput out;
  // Before the map knows them the chairs are only detections.
  stage.process(room.revolution(0), nullptr, out);
  EXPECT_TRUE(out.negatives.empty());
  EXPECT_EQ(out.frame.detections.size(), 2u);
  for (std::uint64_t k = 1; k < 100; ++k) stage.process(room.revolution(k), nullptr, out);
  ASSERT_TRUE(out.pose);
  stage.process(scene.revolution(100), nullptr, out);
  // The free chair is on static structure: one negative per revolution, and it is still a
  // detection (the classifier scores it, the tracker follows it).
  std::vector<Hit> chair = clusters_of(stage.clusters(), scene, 1);
  ASSERT_EQ(chair.size(), 1u);
  EXPECT_TRUE(chair[0].human_sized);
  ASSERT_EQ(out.negatives.size(), 1u);
  const std::uint64_t id = out.negatives[0].cluster_id;
  ASSERT_GE(id, stage.first_cluster_id());
  const Cluster3d& negative = stage.clusters()[id - stage.first_cluster_id()];
  EXPECT_TRUE(negative.on_static_structure);
  EXPECT_EQ(negative.features, out.negatives[0].features);
  EXPECT_EQ(out.negatives[0].label, -1);
  EXPECT_FALSE(out.negatives[0].from_trajectory);
  for (const std::uint32_t i : negative.point_indices) EXPECT_NE(scene.owner[i], 3) << "no sitter in a negative";
  // The sitter is cut from their chair, off the map, and never a structure negative.
  for (const Cluster3d& c : stage.clusters()) {
    std::size_t sitter = 0;
    for (const std::uint32_t i : c.point_indices) sitter += scene.owner[i] == 3;
    if (sitter * 2 > c.point_indices.size()) {
      EXPECT_FALSE(c.on_static_structure);
    }
  }
  EXPECT_EQ(out.frame.detections.size(), 3u);  // two chairs and the sitter
  // Each detection carries its cluster's flag, for the label rules: the free chair's is set.
  std::size_t static_detections = 0;
  for (const Detection& d : out.frame.detections) {
    ASSERT_GE(d.cluster_id, stage.first_cluster_id());
    const Cluster3d& c = stage.clusters()[d.cluster_id - stage.first_cluster_id()];
    EXPECT_EQ(d.on_static_structure, c.on_static_structure);
    static_detections += d.on_static_structure;
  }
  EXPECT_GE(static_detections, 1u);
  // The paper's clustering has no map, so none.
  daemon::Detection3dStageOptions paper = options;
  paper.detection.segmentation = Segmentation::kAdaptive;
  daemon::Detection3dStage adaptive(paper);
  for (std::uint64_t k = 0; k <= 101; ++k) {
    Odometry o;
    o.stamp_ns = static_cast<TimeNs>(k) * 100 * kNsPerMs;
    adaptive.add_odometry(o);
  }
  for (std::uint64_t k = 0; k < 100; ++k) adaptive.process(room.revolution(k), nullptr, out);
  adaptive.process(scene.revolution(100), nullptr, out);
  EXPECT_TRUE(out.negatives.empty());
  for (const Cluster3d& c : adaptive.clusters()) EXPECT_FALSE(c.on_static_structure);
}

TEST(SeparatedSegmentationTest, APersonStandingStillForMinutesStaysDetected) {
  Cloud cloud;
  cloud.person(1, 3.0f, -1.0f);
  cloud.box(2, 6.0f, 9.0f, -3.0f, -2.7f, 0.25f, 2.0f);  // a wall: it does become static
  Detector3d detector;
  const std::size_t n = points_of(cloud, 1);
  for (std::uint64_t k = 0; k < 3000; ++k) {  // 5 minutes at 10 Hz
    const Revolution rev = cloud.revolution(k);
    const RevolutionPose pose = standing_robot(rev);
    const std::vector<Hit> hits = clusters_of(detector.detect(rev, &pose), cloud, 1);
    ASSERT_EQ(hits.size(), 1u) << "revolution " << k;
    ASSERT_EQ(hits[0].own, n) << "revolution " << k;
    ASSERT_TRUE(hits[0].human_sized) << "revolution " << k;
  }
  std::size_t person_static = 0;
  for (std::size_t i = 0; i < detector.filtered().size(); ++i)
    person_static += detector.static_points()[i] != 0 && cloud.owner[detector.filtered().index[i]] == 1;
  EXPECT_EQ(person_static, 0u);
  EXPECT_GT(detector.static_point_count(), points_of(cloud, 2) / 2) << "the wall is static";
}

TEST(SeparatedSegmentationTest, WithoutAPoseTheStaticMapIsOff) {
  Cloud cloud;
  cloud.box(1, 6.0f, 9.0f, -3.0f, -2.7f, 0.25f, 2.0f);
  Detector3d detector;
  for (std::uint64_t k = 0; k < 200; ++k) detector.detect(cloud.revolution(k));
  EXPECT_EQ(detector.static_point_count(), 0u);
  EXPECT_EQ(detector.static_map().static_cells(cloud.revolution(200).end_ns), 0u);
}

TEST(SeparatedSegmentationTest, AdaptiveIsThePapersClusteringUnchanged) {
  Cloud cloud;
  cloud.person(1, 4.0f, 0.0f);
  cloud.person(2, 4.0f, 0.5f);
  cloud.add(3, 4.0f, 0.2f, 0.1f);  // a foot, in the low band under the height filter's cut
  const Revolution rev = cloud.revolution(0);
  Detection3dOptions options;
  options.segmentation = Segmentation::kAdaptive;
  Detector3d detector(options);
  const std::vector<Cluster3d>& clusters = detector.detect(rev);
  FilteredCloud filtered;
  filter_height(rev, options.height, filtered);
  AdaptiveClusterer clusterer(options.clustering);
  Clusters expected;
  clusterer.cluster(filtered.sensor_m, expected);
  EXPECT_EQ(detector.clusters(), expected);
  ASSERT_EQ(clusters.size(), expected.size());
  // Its height filter keeps no low band (no feet given back); the separated one does.
  EXPECT_EQ(effective_height_filter(options).low_band_m, 0.0f);
  EXPECT_TRUE(detector.filtered().low_index.empty());
  EXPECT_EQ(effective_height_filter(Detection3dOptions{}).low_band_m, HeightFilterOptions{}.low_band_m);
  Detector3d separated;
  separated.detect(rev);
  EXPECT_EQ(separated.filtered().low_index.size(), 1u);
}

TEST(SeparatedSegmentationTest, APersonSeenHeadOnIsHumanSizedThoughTheirBoxIsThin) {
  Cloud cloud;
  cloud.seen_head_on(1, 4.0f, 0.0f);
  // A piece of wall as thin, cut short by a doorway: its top, flat at the height filter's 2 m,
  // is no head, and the thin side is not for it.
  cloud.box(2, 6.0f, 6.1f, 2.0f, 2.8f, 0.25f, 1.95f);
  const Revolution rev = cloud.revolution(0);
  Detector3d separated;
  const std::vector<Cluster3d> both = separated.detect(rev);
  ASSERT_EQ(both.size(), 2u);
  const Eigen::Vector3f wall_size = both[1].box.size_m();
  EXPECT_LT(wall_size.x(), 0.2f);
  EXPECT_GE(wall_size.x(), 0.1f);
  EXPECT_LE(wall_size.y(), 1.0f);
  EXPECT_FALSE(both[1].human_sized);
  Cloud alone;
  alone.seen_head_on(1, 4.0f, 0.0f);
  const std::vector<Cluster3d> clusters = separated.detect(alone.revolution(1));
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_LT(clusters[0].box.size_m().x(), 0.2f) << "only the near surface: under the paper's 0.2 m";
  EXPECT_TRUE(clusters[0].human_sized);
  // The paper's clustering keeps the paper's filter: the same person is a volume-filter reject.
  Detection3dOptions paper;
  paper.segmentation = Segmentation::kAdaptive;
  EXPECT_EQ(effective_volume_filter(paper).min_thin_side_m, 0.0f);
  Detector3d adaptive(paper);
  const std::vector<Cluster3d> rejected = adaptive.detect(alone.revolution(1));
  ASSERT_EQ(rejected.size(), 1u);
  EXPECT_FALSE(rejected[0].human_sized);
  // 0 turns the thin side off for the separated segmentation too.
  Detection3dOptions off;
  off.separated_min_thin_side_m = 0.0f;
  Detector3d strict(off);
  const std::vector<Cluster3d> strict_clusters = strict.detect(alone.revolution(1));
  ASSERT_EQ(strict_clusters.size(), 1u);
  EXPECT_FALSE(strict_clusters[0].human_sized);
}

TEST(StaticMapTest, EvidenceGrowsDecaysAndIsHeldBackWhereAPersonIs) {
  StaticMapOptions options;
  StaticMap map(options);
  const std::vector<Eigen::Vector2d> xy = {{1.05, 1.05}, {2.05, 2.05}};
  const std::vector<float> z = {0.5f, 1.7f};
  const std::vector<std::uint8_t> protect = {0, 1};
  TimeNs t = 0;
  for (int k = 0; k < 100; ++k, t += 100 * kNsPerMs) map.update(xy.data(), z.data(), protect.data(), 2, {0, 0}, t, 0.1f);
  EXPECT_TRUE(map.is_static_cell(1.05, 1.05, t));
  EXPECT_FALSE(map.is_static_cell(2.05, 2.05, t)) << "a person's cell never turns static";
  std::vector<std::uint8_t> is_static;
  const std::vector<Eigen::Vector2d> query = {{1.05, 1.05}, {1.05, 1.05}, {2.05, 2.05}};
  const std::vector<float> qz = {0.55f, 0.9f, 1.0f};  // within the margin, above the top, person
  EXPECT_EQ(map.classify(query.data(), qz.data(), 3, is_static), 1u);
  EXPECT_EQ(is_static, (std::vector<std::uint8_t>{1, 0, 0}));
  // Taken away: forgotten after (max - after) / decay seconds.
  EXPECT_FALSE(map.is_static_cell(1.05, 1.05, t + static_cast<TimeNs>(20 * kNsPerS)));
}

// A new data timeline (a recording replayed again faster than real time) starts the map afresh:
// nothing is static, and the next update places the grid again at its own time.
TEST(StaticMapTest, ClearForgetsEverythingAndTheNextUpdatePlacesTheGridAgain) {
  StaticMap map;
  const std::vector<Eigen::Vector2d> xy = {{1.05, 1.05}};
  const std::vector<float> z = {0.5f};
  TimeNs t = 100 * kNsPerS;
  for (int k = 0; k < 100; ++k, t += 100 * kNsPerMs) map.update(xy.data(), z.data(), nullptr, 1, {0, 0}, t, 0.1f);
  std::vector<std::uint8_t> is_static;
  ASSERT_EQ(map.classify(xy.data(), z.data(), 1, is_static), 1u);
  map.clear();
  EXPECT_EQ(map.classify(xy.data(), z.data(), 1, is_static), 0u);
  // 90 s earlier than the old updates: taken as the new start, and static again after ~7 s.
  t = 10 * kNsPerS;
  map.update(xy.data(), z.data(), nullptr, 1, {0, 0}, t, 0.1f);
  EXPECT_FALSE(map.is_static_cell(1.05, 1.05, t));
  for (int k = 0; k < 100; ++k) map.update(xy.data(), z.data(), nullptr, 1, {0, 0}, t += 100 * kNsPerMs, 0.1f);
  EXPECT_TRUE(map.is_static_cell(1.05, 1.05, t));
  EXPECT_EQ(map.classify(xy.data(), z.data(), 1, is_static), 1u);
}

// Rendered atrium: the separated segmentation cuts out clearly more people than the paper's.
TEST(SeparatedSegmentationTest, AtriumClusteringRecallRises) {
  std::vector<tools::LabelledRevolution> revolutions;
  {
    auto source = tools::render_scene(tools::default_scene_path("atrium"), 5, 2.0);
    tools::LabelledRevolution r;
    while (source->next(r)) revolutions.push_back(r);
  }
  ASSERT_GE(revolutions.size(), 15u);
  const auto recall = [&](Segmentation segmentation) {
    Detection3dOptions options;
    options.height.sensor_to_robot = Eigen::Isometry3f(Eigen::Translation3f(0.1f, 0.0f, 0.85f));
    options.segmentation = segmentation;
    Detector3d detector(options);
    std::size_t people = 0, clustered = 0;
    for (const tools::LabelledRevolution& r : revolutions) {
      const std::vector<tools::VisiblePerson> visible = tools::visible_people(r);
      std::set<std::uint32_t> found;
      for (const Cluster3d& c : detector.detect(r.revolution)) {
        if (!c.human_sized) continue;
        const tools::ClusterTruth truth = tools::cluster_truth(r, c.point_indices, visible);
        if (truth.best_iou > 0.5) found.insert(truth.best_person);
      }
      for (const tools::VisiblePerson& p : visible) {
        if (p.points < 10) continue;
        ++people;
        clustered += found.count(p.object_id);
      }
    }
    return static_cast<double>(clustered) / static_cast<double>(people);
  };
  const double adaptive = recall(Segmentation::kAdaptive);
  const double separated = recall(Segmentation::kSeparated);
  EXPECT_GT(separated, adaptive + 0.1) << "adaptive " << adaptive << ", separated " << separated;
}

}  // namespace
}  // namespace motl
