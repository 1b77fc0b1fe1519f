// The fast grid clusterer against the PCL oracle (identical clusters, canonical order), on
// adversarial synthetic clouds and on rendered atrium revolutions; the adaptive ring partition.

#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "labelled_revolutions.hpp"
#include "motl/core/adaptive_clustering.hpp"
#include "motl/core/euclidean_clustering.hpp"
#include "motl/core/height_filter.hpp"

namespace motl {
namespace {

using Cloud = std::vector<Eigen::Vector3f>;

std::vector<std::uint32_t> all_indices(const Cloud& cloud) {
  std::vector<std::uint32_t> subset(cloud.size());
  std::iota(subset.begin(), subset.end(), std::uint32_t{0});
  return subset;
}

Clusters grid_clusters(const Cloud& cloud, const EuclideanClusteringParams& params) {
  const auto subset = all_indices(cloud);
  EuclideanClusterer clusterer;
  Clusters out;
  clusterer.cluster(cloud, subset.data(), subset.size(), params, out);
  return out;
}

Clusters pcl_clusters(const Cloud& cloud, const EuclideanClusteringParams& params) {
  const auto subset = all_indices(cloud);
  Clusters out;
  cluster_euclidean_pcl(cloud, subset.data(), subset.size(), params, out);
  return out;
}

// Cluster sizes, in canonical order.
std::vector<std::size_t> sizes(const Clusters& c) {
  std::vector<std::size_t> s;
  for (std::size_t k = 0; k < c.size(); ++k) s.push_back(c.points(k));
  return s;
}

// The largest x1 > x0 with squared_distance < threshold (just inside) and the next float (just
// outside): the boundary of the neighbour predicate, found in float.
std::pair<float, float> boundary_pair(float x0, float tolerance_m) {
  const float thr = neighbour_threshold_sq(tolerance_m);
  const auto d2 = [&](float x1) { return squared_distance({x0, 0, 0}, {x1, 0, 0}); };
  float x1 = x0 + tolerance_m;
  while (d2(x1) >= thr) x1 = std::nextafter(x1, x0);
  while (d2(std::nextafter(x1, 1e9f)) < thr) x1 = std::nextafter(x1, 1e9f);
  return {x1, std::nextafter(x1, 1e9f)};
}

TEST(EuclideanClusteringTest, EmptyInputGivesNoClusters) {
  const Cloud cloud;
  EXPECT_TRUE(grid_clusters(cloud, {}).empty());
  EXPECT_TRUE(pcl_clusters(cloud, {}).empty());
}

TEST(EuclideanClusteringTest, OnePointIsAClusterOnlyWhenMinSizeAllowsIt) {
  const Cloud cloud{{1.0f, 2.0f, 0.5f}};
  EXPECT_TRUE(grid_clusters(cloud, {0.1f, 5, 30000}).empty());
  const Clusters one = grid_clusters(cloud, {0.1f, 1, 30000});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(*one.begin(0), 0u);
  EXPECT_EQ(one, pcl_clusters(cloud, {0.1f, 1, 30000}));
}

TEST(EuclideanClusteringTest, PointsExactlyAtTheToleranceAreNotNeighboursAsInPcl) {
  // 0.5 and 0.25 are exact in float: squared distance == threshold, and PCL keeps only dist < r².
  const Cloud exact{{0.0f, 0.0f, 0.0f}, {0.5f, 0.0f, 0.0f}, {0.5f, 0.5f, 0.0f}, {0.5f, 0.5f, 0.5f}};
  const EuclideanClusteringParams params{0.5f, 1, 30000};
  EXPECT_EQ(grid_clusters(exact, params).size(), 4u);
  EXPECT_EQ(grid_clusters(exact, params), pcl_clusters(exact, params));
}

TEST(EuclideanClusteringTest, OneUlpInsideTheToleranceJoinsAndOneUlpOutsideSplitsAsInPcl) {
  for (const float tolerance_m : {0.1f, 0.3f, 0.7f, 1.4f}) {
    // A chain along x whose gaps alternate just inside and just outside the tolerance.
    Cloud cloud;
    float x = 3.0f;
    for (int k = 0; k < 12; ++k) {
      cloud.push_back({x, 1.0f, 0.5f});
      const auto [inside, outside] = boundary_pair(x, tolerance_m);
      x = (k % 2 == 0) ? inside : outside;
    }
    const EuclideanClusteringParams params{tolerance_m, 1, 30000};
    const Clusters grid = grid_clusters(cloud, params);
    EXPECT_EQ(sizes(grid), std::vector<std::size_t>(6, 2)) << "tolerance " << tolerance_m;
    EXPECT_EQ(grid, pcl_clusters(cloud, params)) << "tolerance " << tolerance_m;
  }
}

TEST(EuclideanClusteringTest, DiagonalNeighboursAcrossColumnCornersAreFound) {
  // Pairs that differ in x, y and z at once, just inside the tolerance, around many grid offsets.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::normal_distribution<float> dir(0.0f, 1.0f);
  Cloud cloud;
  const float tol = 0.3f;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3f a(u(rng), u(rng), u(rng));
    const Eigen::Vector3f d = Eigen::Vector3f(dir(rng), dir(rng), dir(rng)).normalized();
    cloud.push_back(a);
    cloud.push_back(a + d * (tol * (k % 2 == 0 ? 0.9999f : 1.0001f)));
  }
  const EuclideanClusteringParams params{tol, 1, 30000};
  EXPECT_EQ(grid_clusters(cloud, params), pcl_clusters(cloud, params));
}

TEST(EuclideanClusteringTest, CoincidentPointsFormOneCluster) {
  Cloud cloud(40, Eigen::Vector3f(2.0f, -1.0f, 0.3f));
  cloud.push_back({2.05f, -1.0f, 0.3f});
  cloud.resize(cloud.size() + 10, Eigen::Vector3f(9.0f, 9.0f, 9.0f));  // a separate stack
  const EuclideanClusteringParams params{0.1f, 5, 30000};
  const Clusters grid = grid_clusters(cloud, params);
  EXPECT_EQ(sizes(grid), (std::vector<std::size_t>{41, 10}));
  EXPECT_EQ(grid, pcl_clusters(cloud, params));
}

TEST(EuclideanClusteringTest, AChainIsOneClusterThroughTransitivity) {
  Cloud cloud;
  for (int k = 0; k < 3000; ++k) {
    const float t = 0.05f * static_cast<float>(k);
    cloud.push_back({std::cos(t * 0.05f) * (5.0f + 0.01f * t), std::sin(t * 0.05f) * (5.0f + 0.01f * t), 0.001f * t});
  }
  // Shuffle so the chain is not visited in order.
  std::mt19937 rng(3);
  std::shuffle(cloud.begin(), cloud.end(), rng);
  const EuclideanClusteringParams params{0.1f, 5, 30000};
  const Clusters grid = grid_clusters(cloud, params);
  EXPECT_EQ(sizes(grid), (std::vector<std::size_t>{3000}));
  EXPECT_EQ(grid, pcl_clusters(cloud, params));
}

Cloud cylinder(float cx, float cy, float radius_m, float height_m, int rings, int per_ring) {
  Cloud c;
  for (int r = 0; r < rings; ++r) {
    for (int k = 0; k < per_ring; ++k) {
      const float a = 6.2831853f * static_cast<float>(k) / static_cast<float>(per_ring);
      c.push_back({cx + radius_m * std::cos(a), cy + radius_m * std::sin(a),
                   height_m * static_cast<float>(r) / static_cast<float>(rings - 1)});
    }
  }
  return c;
}

TEST(EuclideanClusteringTest, TwoPeopleTouchingMergeAndTwoPeopleApartDoNot) {
  const EuclideanClusteringParams params{0.2f, 5, 30000};
  for (const float gap_m : {0.05f, 0.35f}) {
    Cloud cloud = cylinder(3.0f, 0.0f, 0.25f, 1.7f, 12, 24);
    const Cloud other = cylinder(3.0f, 0.5f + gap_m, 0.25f, 1.7f, 12, 24);
    cloud.insert(cloud.end(), other.begin(), other.end());
    const Clusters grid = grid_clusters(cloud, params);
    EXPECT_EQ(grid.size(), gap_m < 0.2f ? 1u : 2u) << "gap " << gap_m;
    EXPECT_EQ(grid, pcl_clusters(cloud, params)) << "gap " << gap_m;
  }
}

TEST(EuclideanClusteringTest, ClustersOutsideTheSizeLimitsAreDroppedNotSplit) {
  Cloud cloud;
  for (int k = 0; k < 11; ++k) cloud.push_back({0.05f * static_cast<float>(k), 0.0f, 0.0f});  // 11
  for (int k = 0; k < 10; ++k) cloud.push_back({5.0f + 0.05f * static_cast<float>(k), 0.0f, 0.0f});  // 10
  for (int k = 0; k < 4; ++k) cloud.push_back({9.0f + 0.05f * static_cast<float>(k), 0.0f, 0.0f});  // 4
  const EuclideanClusteringParams params{0.1f, 5, 10};
  const Clusters grid = grid_clusters(cloud, params);
  EXPECT_EQ(sizes(grid), (std::vector<std::size_t>{10}));
  EXPECT_EQ(*grid.begin(0), 11u);
  EXPECT_EQ(grid, pcl_clusters(cloud, params));
}

TEST(EuclideanClusteringTest, LongDenseWallMatchesPcl) {
  // 20 m of wall at x = 10 m sampled like a VLP-16 (3.5 cm across, 16 lines 2° apart), with noise.
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  Cloud cloud;
  for (int line = 0; line < 16; ++line) {
    for (int k = 0; k < 570; ++k) {
      cloud.push_back({10.0f + noise(rng), -10.0f + 0.035f * static_cast<float>(k),
                       -2.6f + 0.35f * static_cast<float>(line) + noise(rng)});
    }
  }
  for (const float tol : {0.1f, 0.3f, 0.4f, 1.4f}) {
    const EuclideanClusteringParams params{tol, 5, 30000};
    EXPECT_EQ(grid_clusters(cloud, params), pcl_clusters(cloud, params)) << "tolerance " << tol;
  }
}

TEST(EuclideanClusteringTest, RandomCloudsOfManyDensitiesMatchPcl) {
  for (std::uint32_t seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-4.0f, 4.0f);
    Cloud cloud(200 + 100 * seed);
    for (auto& p : cloud) p = {u(rng), u(rng), 0.25f * u(rng)};
    // Some coincident points.
    for (int k = 0; k < 20; ++k) cloud.push_back(cloud[static_cast<std::size_t>(k) * 7]);
    const EuclideanClusteringParams params{0.1f + 0.05f * static_cast<float>(seed % 8), 2, 400};
    EXPECT_EQ(grid_clusters(cloud, params), pcl_clusters(cloud, params)) << "seed " << seed;
  }
}

TEST(EuclideanClusteringTest, HugeExtentsWithCoarseCellsStillMatchPcl) {
  // 2 km across at a 0.1 m tolerance: too many fine cells, so cells are coarse and not cliques.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  Cloud cloud;
  for (int k = 0; k < 300; ++k) cloud.push_back({u(rng), u(rng), u(rng)});
  cloud.push_back({2000.0f, 0.0f, 0.0f});
  const EuclideanClusteringParams params{0.1f, 1, 30000};
  EXPECT_EQ(grid_clusters(cloud, params), pcl_clusters(cloud, params));
}

TEST(EuclideanClusteringTest, SubsetValuesAreReported) {
  const Cloud cloud{{0, 0, 0}, {50, 50, 50}, {0.05f, 0, 0}, {50, 50, 50}, {0.1f, 0, 0}};
  const std::vector<std::uint32_t> subset{0, 2, 4};
  EuclideanClusterer clusterer;
  Clusters out;
  clusterer.cluster(cloud, subset.data(), subset.size(), {0.1f, 1, 100}, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.indices, (std::vector<std::uint32_t>{0, 2, 4}));
}

TEST(AdaptiveClusteringTest, RingsFollowThePapersBoundariesInclusiveOutside) {
  const AdaptiveClusterer clusterer;
  ASSERT_EQ(clusterer.ring_count(), 14u);
  EXPECT_EQ(clusterer.ring_of({0, 0, 0}), -1);
  EXPECT_EQ(clusterer.ring_of({2.0f, 0, 0}), 0);
  EXPECT_EQ(clusterer.ring_of({std::nextafter(2.0f, 3.0f), 0, 0}), 1);
  EXPECT_EQ(clusterer.ring_of({0, 5.0f, 0}), 1);
  EXPECT_EQ(clusterer.ring_of({0, 0, std::nextafter(5.0f, 6.0f)}), 2);
  EXPECT_EQ(clusterer.ring_of({22.0f, 0, 0}), 7);  // the 2 m wide eighth ring: 20..22 m
  EXPECT_EQ(clusterer.ring_of({23.0f, 0, 0}), 8);
  EXPECT_EQ(clusterer.ring_of({40.0f, 0, 0}), 13);
  EXPECT_EQ(clusterer.ring_of({std::nextafter(40.0f, 41.0f), 0, 0}), -1);
  EXPECT_FLOAT_EQ(clusterer.tolerance_m(0), 0.1f);
  EXPECT_FLOAT_EQ(clusterer.tolerance_m(13), 1.4f);
}

TEST(AdaptiveClusteringTest, AnObjectOnARingBoundaryIsSplitInTwo) {
  // A row of points along x from 4.5 to 5.5 m: the 5 m boundary cuts it.
  Cloud cloud;
  for (int k = 0; k <= 20; ++k) cloud.push_back({4.5f + 0.05f * static_cast<float>(k), 0.0f, 0.0f});
  AdaptiveClusterer clusterer;
  Clusters grid, reference;
  clusterer.cluster(cloud, grid);
  clusterer.cluster(cloud, reference, ClusteringMethod::kPclReference);
  EXPECT_EQ(sizes(grid), (std::vector<std::size_t>{11, 10}));
  EXPECT_EQ(grid, reference);
}

TEST(AdaptiveClusteringTest, TheOptionalMergeJoinsWhatTheBoundarySplitAndNothingElse) {
  Cloud cloud;
  // The same row across the 5 m boundary, plus two objects in rings 1 and 2 a metre apart.
  for (int k = 0; k <= 20; ++k) cloud.push_back({4.5f + 0.05f * static_cast<float>(k), 0.0f, 0.0f});
  for (int k = 0; k < 8; ++k) cloud.push_back({0.0f, 4.4f + 0.05f * static_cast<float>(k), 0.0f});   // ring 1
  for (int k = 0; k < 8; ++k) cloud.push_back({0.0f, 5.75f + 0.05f * static_cast<float>(k), 0.0f});  // ring 2
  AdaptiveClusteringOptions options;
  options.merge_ring_splits = true;
  AdaptiveClusterer merging(options);
  Clusters merged;
  merging.cluster(cloud, merged);
  ASSERT_EQ(sizes(merged), (std::vector<std::size_t>{21, 8, 8}));
  for (std::size_t i = 1; i < merged.points(0); ++i) EXPECT_LT(merged.begin(0)[i - 1], merged.begin(0)[i]);
  // Off (the default), the row stays cut, as in the paper's code.
  Clusters plain;
  AdaptiveClusterer().cluster(cloud, plain);
  EXPECT_EQ(sizes(plain), (std::vector<std::size_t>{11, 10, 8, 8}));
}

TEST(AdaptiveClusteringTest, ClustersOfAllRingsAreInCanonicalOrder) {
  Cloud cloud;
  // Interleave points of three far-apart objects in different rings.
  for (int k = 0; k < 10; ++k) {
    cloud.push_back({30.0f + 0.1f * static_cast<float>(k), 0.0f, 0.0f});
    cloud.push_back({1.0f, 0.01f * static_cast<float>(k), 0.0f});
    cloud.push_back({0.0f, 12.0f, 0.02f * static_cast<float>(k)});
  }
  AdaptiveClusterer clusterer;
  Clusters out;
  clusterer.cluster(cloud, out);
  ASSERT_EQ(out.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(*out.begin(k), k);
    EXPECT_TRUE(std::is_sorted(out.begin(k), out.end(k)));
  }
}

TEST(AdaptiveClusteringTest, GridEqualsPclOnRenderedAtriumRevolutions) {
  auto source = tools::render_scene(tools::default_scene_path("atrium"), 1, 2.0);
  tools::LabelledRevolution labelled;
  HeightFilterOptions height;
  height.sensor_to_robot = Eigen::Translation3f(0.1f, 0.0f, 0.85f);  // the atrium's mount
  FilteredCloud filtered;
  AdaptiveClusterer clusterer;
  Clusters grid, reference;
  int revolutions = 0;
  std::size_t clusters = 0;
  while (source->next(labelled)) {
    filter_height(labelled.revolution, height, filtered);
    clusterer.cluster(filtered.sensor_m, grid);
    clusterer.cluster(filtered.sensor_m, reference, ClusteringMethod::kPclReference);
    ASSERT_EQ(grid, reference) << "revolution " << labelled.revolution.index;
    clusters += grid.size();
    ++revolutions;
  }
  EXPECT_GE(revolutions, 15);
  EXPECT_GT(clusters, static_cast<std::size_t>(revolutions) * 5);  // the scene is not empty
}

}  // namespace
}  // namespace motl
