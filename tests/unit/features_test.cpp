// The 61-D features on hand-built clusters with known values.

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "motl/core/cluster_features.hpp"

namespace motl {
namespace {

struct Built {
  std::vector<Eigen::Vector3f> robot_m;
  std::vector<float> range_m;
  std::vector<std::uint8_t> intensity;
  void add(const Eigen::Vector3f& p, std::uint8_t i = 0) {
    robot_m.push_back(p);
    range_m.push_back(p.norm());
    intensity.push_back(i);
  }
  FeatureVector features() const {
    return compute_features(ClusterPoints{robot_m.data(), range_m.data(), intensity.data(), robot_m.size()});
  }
};

// The 8 corners of a box of half-sizes (a, b, c) centred at `centre`.
Built box_corners(const Eigen::Vector3f& centre, float a, float b, float c) {
  Built built;
  for (const float sx : {-1.0f, 1.0f}) {
    for (const float sy : {-1.0f, 1.0f}) {
      for (const float sz : {-1.0f, 1.0f}) built.add(centre + Eigen::Vector3f(sx * a, sy * b, sz * c));
    }
  }
  return built;
}

TEST(FeaturesTest, EmptyClusterGivesZeros) {
  const FeatureVector f = compute_features(ClusterPoints{});
  for (const float v : f) EXPECT_EQ(v, 0.0f);
}

TEST(FeaturesTest, CountAndMinimumRangeAreTheDistanceNotItsSquare) {
  Built built = box_corners({5.0f, 0.0f, 1.0f}, 0.2f, 0.1f, 0.5f);
  built.range_m[3] = 3.0f;  // the caller's range is taken as given
  const FeatureVector f = built.features();
  EXPECT_EQ(f[kFeatNumPoints], 8.0f);
  EXPECT_FLOAT_EQ(f[kFeatMinRange], 3.0f);
}

TEST(FeaturesTest, CovarianceAndNormalisedInertiaOfABoxAreItsSecondMoments) {
  const float a = 0.2f, b = 0.1f, c = 0.5f;
  const FeatureVector f = box_corners({5.0f, 0.0f, 1.0f}, a, b, c).features();
  // Viewing frame = robot axes for a cluster straight ahead; corners: E[x²] = a², others 0.
  const float expected_cov[6] = {a * a, 0, 0, b * b, 0, c * c};
  const float expected_inertia[6] = {b * b + c * c, 0, 0, a * a + c * c, 0, a * a + b * b};
  for (std::size_t e = 0; e < 6; ++e) {
    EXPECT_NEAR(f[kFeatCovariance + e], expected_cov[e], 1e-6) << "entry " << e;
    EXPECT_NEAR(f[kFeatInertia + e], expected_inertia[e], 1e-6) << "entry " << e;
  }
}

TEST(FeaturesTest, CovarianceOfATiltedLineHasItsCrossTerm) {
  Built built;
  for (int k = -5; k <= 5; ++k) built.add({8.0f + 0.1f * static_cast<float>(k), 0.0f, 1.0f + 0.1f * static_cast<float>(k)});
  const FeatureVector f = built.features();
  const double var = 0.01 * 110.0 / 11.0;  // (1/N) Σ (0.1k)², k = -5..5
  EXPECT_NEAR(f[kFeatCovariance + 0], var, 1e-5);  // xx
  EXPECT_NEAR(f[kFeatCovariance + 2], var, 1e-5);  // xz
  EXPECT_NEAR(f[kFeatCovariance + 5], var, 1e-5);  // zz
  EXPECT_NEAR(f[kFeatInertia + 2], -var, 1e-5);    // −E[xz]
}

TEST(FeaturesTest, ShapeFeaturesDoNotDependOnTheBearing) {
  // The same box seen ahead and seen to the left (rotated with its bearing) gives the same f3-f8.
  Built ahead = box_corners({6.0f, 0.0f, 1.0f}, 0.3f, 0.1f, 0.8f);
  Built left;
  for (std::size_t i = 0; i < ahead.robot_m.size(); ++i) {
    const Eigen::Vector3f& p = ahead.robot_m[i];
    left.add({-p.y(), p.x(), p.z()}, ahead.intensity[i]);
  }
  const FeatureVector fa = ahead.features();
  const FeatureVector fl = left.features();
  for (std::size_t i = 0; i < kFeatureCount; ++i) EXPECT_NEAR(fa[i], fl[i], 1e-5) << "feature " << i;
  // Seen ahead, depth is x: the 0.6 m side; width is y: 0.2 m (bottom slab holds z = 0.2).
  EXPECT_NEAR(fa[kFeatSlices + 0], 0.6f, 1e-5);
  EXPECT_NEAR(fa[kFeatSlices + 1], 0.2f, 1e-5);
}

TEST(FeaturesTest, SlicesHoldEachSlabsDepthAndWidthBottomToTop) {
  Built built;
  // Slab j (of 10 over z in [0, 1.0]) holds a rectangle of depth 0.05·(j+1) and width 0.02·(j+1);
  // slab 4 is empty except that z = 1.0 falls into the top slab.
  for (int j = 0; j < 10; ++j) {
    if (j == 4) continue;
    const float z = 0.1f * static_cast<float>(j) + 0.05f;
    const float d = 0.05f * static_cast<float>(j + 1) / 2.0f;
    const float w = 0.02f * static_cast<float>(j + 1) / 2.0f;
    for (const float sx : {-1.0f, 1.0f}) {
      for (const float sy : {-1.0f, 1.0f}) built.add({4.0f + sx * d, sy * w, z});
    }
  }
  built.add({4.0f, 0.0f, 0.0f});   // sets z_min = 0
  built.add({4.0f, 0.0f, 1.0f});   // z_max = 1: in the top slab, not an eleventh
  const FeatureVector f = built.features();
  for (std::size_t j = 0; j < kSliceCount; ++j) {
    const float depth = j == 4 ? 0.0f : 0.05f * static_cast<float>(j + 1);
    const float width = j == 4 ? 0.0f : 0.02f * static_cast<float>(j + 1);
    EXPECT_NEAR(f[kFeatSlices + 2 * j], depth, 2e-4) << "slab " << j;
    EXPECT_NEAR(f[kFeatSlices + 2 * j + 1], width, 2e-4) << "slab " << j;
  }
}

TEST(FeaturesTest, AFlatClusterHasZeroSlices) {
  Built built;
  for (int k = 0; k < 6; ++k) built.add({3.0f + 0.1f * static_cast<float>(k), 0.2f * static_cast<float>(k), 1.0f});
  const FeatureVector f = built.features();
  for (std::size_t i = 0; i < 2 * kSliceCount; ++i) EXPECT_EQ(f[kFeatSlices + i], 0.0f);
}

TEST(FeaturesTest, IntensityHistogramIsNormalisedOverTheFixedRangeWithMeanAndStd) {
  Built built;
  const std::uint8_t values[] = {0, 10, 11, 100, 255, 255, 255, 30};
  for (const std::uint8_t v : values) built.add({5.0f, 0.0f, 1.0f}, v);
  const FeatureVector f = built.features();
  std::vector<float> expected(kHistogramBins, 0.0f);
  // bin = ⌊v·25/256⌋: 0→0, 10→0, 11→1, 30→2, 100→9, 255→24.
  expected[0] = 2.0f / 8;
  expected[1] = 1.0f / 8;
  expected[2] = 1.0f / 8;
  expected[9] = 1.0f / 8;
  expected[24] = 3.0f / 8;
  for (std::size_t b = 0; b < kHistogramBins; ++b) EXPECT_FLOAT_EQ(f[kFeatHistogram + b], expected[b]) << "bin " << b;
  double mean = 0;
  for (const auto v : values) mean += v;
  mean /= 8;
  double var = 0;
  for (const auto v : values) var += (v - mean) * (v - mean);
  var /= 8;  // population
  EXPECT_NEAR(f[kFeatIntensityMean], mean, 1e-4);
  EXPECT_NEAR(f[kFeatIntensityStd], std::sqrt(var), 1e-4);
}

TEST(FeaturesTest, EqualIntensitiesFillOneBinWithZeroStd) {
  Built built;
  for (int k = 0; k < 5; ++k) built.add({5.0f, 0.1f * static_cast<float>(k), 1.0f}, 42);
  const FeatureVector f = built.features();
  EXPECT_FLOAT_EQ(f[kFeatHistogram + 4], 1.0f);  // 42·25/256 = 4.1
  EXPECT_FLOAT_EQ(f[kFeatIntensityMean], 42.0f);
  EXPECT_FLOAT_EQ(f[kFeatIntensityStd], 0.0f);
}

TEST(FeaturesTest, HorizontalThicknessIsTheSpreadAroundTheBestVerticalPlane) {
  // A piece of wall 0.8 m long, diagonal to the line of sight, with ±1 cm of noise across it: its
  // points lie 1 cm (RMS) from a vertical plane, however it is turned.
  Built wall;
  const Eigen::Vector2f along = Eigen::Vector2f(1.0f, 1.0f).normalized();
  const Eigen::Vector2f across(-along.y(), along.x());
  for (int i = 0; i < 40; ++i) {
    for (int k = 0; k < 5; ++k) {
      const float t = -0.4f + 0.02f * static_cast<float>(i);
      const float noise = (i + k) % 2 == 0 ? 0.01f : -0.01f;
      const Eigen::Vector2f xy = Eigen::Vector2f(2.0f, -1.0f) + t * along + noise * across;
      wall.add({xy.x(), xy.y(), 0.3f + 0.25f * static_cast<float>(k)});
    }
  }
  EXPECT_NEAR(horizontal_thickness_m(wall.features()), 0.01, 1e-4);
  // A body-sized ring of points (a torso 0.45 x 0.25 m): far from any plane.
  Built torso;
  for (int i = 0; i < 36; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / 36.0;
    torso.add({static_cast<float>(4.0 + 0.125 * std::cos(a)), static_cast<float>(0.225 * std::sin(a)), 1.2f});
  }
  // The smaller semi-axis over √2: the RMS distance of an ellipse's points from its long axis.
  EXPECT_NEAR(horizontal_thickness_m(torso.features()), 0.125 / std::sqrt(2.0), 1e-3);
  // Non-finite covariance: 0 (flat), never NaN.
  FeatureVector bad{};
  bad[kFeatCovariance] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(horizontal_thickness_m(bad), 0.0);
  bad[kFeatCovariance] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(horizontal_thickness_m(bad), 0.0);
  EXPECT_EQ(horizontal_thickness_m(FeatureVector{}), 0.0);
}

}  // namespace
}  // namespace motl
