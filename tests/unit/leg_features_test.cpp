// Leg detector front end: segmentation (splitConnected) and the 14 features (calcLegFeatures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/SVD>

#include "leg_test_scan.hpp"
#include "motl/core/leg_features.hpp"

namespace motl {
namespace {

using test::Circle;
using test::kDeg;
using test::kPi;
using test::Segment;

// Points given directly, all valid, indices 0..n-1.
ScanPoints points_of(const std::vector<Eigen::Vector2d>& p) {
  ScanPoints out;
  out.point_m = p;
  out.valid.assign(p.size(), 1);
  for (const auto& q : p) out.range_m.push_back(q.norm());
  return out;
}

std::vector<std::uint32_t> iota(std::size_t n, std::uint32_t first = 0) {
  std::vector<std::uint32_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = first + static_cast<std::uint32_t>(i);
  return v;
}

LegFeatureVector features_of(const ScanPoints& points, const std::vector<std::uint32_t>& idx) {
  return leg_features(points, idx.data(), idx.size());
}

// leg_detector's calcLegFeatures transliterated (float arithmetic, OpenCV's cvSVD/cvSolve replaced
// by Eigen's JacobiSVD): the oracle for the production code, which computes the same quantities
// differently (closed-form eigenvalues, a centred circle fit, |l × r| / 2 for Heron's area).
LegFeatureVector original_features(const std::vector<Eigen::Vector2d>& pts) {
  const int n = static_cast<int>(pts.size());
  std::vector<float> x(pts.size()), y(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    x[i] = static_cast<float>(pts[i].x());
    y[i] = static_cast<float>(pts[i].y());
  }
  float xm = 0, ym = 0;
  for (int i = 0; i < n; ++i) {
    xm += x[i] / static_cast<float>(n);
    ym += y[i] / static_cast<float>(n);
  }
  std::vector<float> xs = x, ys = y;
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  const float xmed = 0.5f * (xs[(n - 1) / 2] + xs[n / 2]);
  const float ymed = 0.5f * (ys[(n - 1) / 2] + ys[n / 2]);
  double sstd = 0, smed = 0;
  for (int i = 0; i < n; ++i) {
    sstd += std::pow(x[i] - xm, 2) + std::pow(y[i] - ym, 2);
    smed += std::sqrt(std::pow(x[i] - xmed, 2) + std::pow(y[i] - ymed, 2));
  }
  LegFeatureVector f{};
  f[0] = static_cast<float>(std::sqrt(1.0 / (n - 1.0) * sstd));
  f[1] = static_cast<float>(smed / n);
  f[2] = f[3] = 0;  // the oracle sees no neighbours
  f[4] = std::sqrt(std::pow(x[0] - x[n - 1], 2.0f) + std::pow(y[0] - y[n - 1], 2.0f));
  Eigen::MatrixXd centred(n, 2), a(n, 3);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    centred(i, 0) = x[i] - xm;
    centred(i, 1) = y[i] - ym;
    a.row(i) << -2.0 * x[i], -2.0 * y[i], 1.0;
    b(i) = -std::pow(x[i], 2) - std::pow(y[i], 2);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinU);
  const Eigen::MatrixXd rot = svd.matrixU() * svd.singularValues().asDiagonal();
  f[5] = static_cast<float>(rot.col(1).squaredNorm());
  const Eigen::VectorXd sol = a.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);
  const float xc = static_cast<float>(sol(0)), yc = static_cast<float>(sol(1));
  const float rc = static_cast<float>(std::sqrt(std::pow(xc, 2) + std::pow(yc, 2) - sol(2)));
  float circ = 0;
  for (int i = 0; i < n; ++i) circ += std::pow(rc - std::sqrt(std::pow(xc - x[i], 2.0f) + std::pow(yc - y[i], 2.0f)), 2.0f);
  f[6] = circ;
  f[7] = rc;
  float curv = 0, blen = 0, last_seg = 0, ang = 0;
  double breg_sq = 0;
  for (int i = 0; i + 2 < n; ++i) {
    const float mlx = x[i + 2] - x[i + 1], mly = y[i + 2] - y[i + 1];
    const float mrx = x[i] - x[i + 1], mry = y[i] - y[i + 1];
    const float lrx = x[i + 2] - x[i], lry = y[i + 2] - y[i];
    const float lml = std::sqrt(mlx * mlx + mly * mly), lmr = std::sqrt(mrx * mrx + mry * mry),
                llr = std::sqrt(lrx * lrx + lry * lry);
    blen += lmr;
    breg_sq += lmr * lmr;
    last_seg = lml;
    float th = std::atan2((mlx * mry - mly * mrx) / (lmr * lmr), (mlx * mrx + mly * mry) / (lmr * lmr));
    if (th < 0) th += static_cast<float>(2 * kPi);
    ang += th / static_cast<float>(n);
    const float s = 0.5f * (lml + lmr + llr);
    const float area = std::sqrt(std::max(0.0f, s * (s - lml) * (s - lmr) * (s - llr)));
    curv += (th > 0 ? 1.0f : -1.0f) * 4 * area / (lml * lmr * llr * static_cast<float>(n));
  }
  blen += last_seg;
  breg_sq += last_seg * last_seg;
  f[8] = blen;
  f[9] = ang;
  f[10] = curv;
  f[11] = static_cast<float>(std::sqrt((breg_sq - std::pow(blen, 2) / n) / (n - 1)));
  double siav = 0, siav_sq = 0;
  for (int m = 1; m + 1 < n; ++m) {
    const float mlx = x[0] - x[m], mly = y[0] - y[m], mrx = x[n - 1] - x[m], mry = y[n - 1] - y[m];
    const float lmr = std::sqrt(mrx * mrx + mry * mry);
    float th = std::atan2((mlx * mry - mly * mrx) / (lmr * lmr), (mlx * mrx + mly * mry) / (lmr * lmr));
    if (th < 0) th += static_cast<float>(2 * kPi);
    siav += th;
    siav_sq += th * th;
  }
  f[12] = static_cast<float>(siav / n);
  f[13] = static_cast<float>(std::sqrt((siav_sq - siav * siav / n) / (n - 1)));
  return f;
}

TEST(LegFeaturesTest, CircleArcGivesItsRadiusZeroCircularityAndItsAngles) {
  const double r = 0.1;
  const Eigen::Vector2d centre(2.0, 0.3);
  const LaserScan scan = test::render({{centre, r}});
  const LegSegments segments = segment_scan(scan);
  ASSERT_EQ(segments.size(), 1u);
  ScanPoints points;
  to_points(scan, points);
  const std::size_t n = segments.count(0);
  ASSERT_GE(n, 15u);  // ~0.2 m / (2 m · 0.25°)
  const LegFeatureVector f = leg_features(points, segments.data(0), n);
  EXPECT_NEAR(f[kLegRadius], r, 1e-4);
  EXPECT_LT(f[kLegCircularity], 1e-8);
  EXPECT_GT(f[kLegLinearity], 1e-4);  // an arc is not a line
  // Nothing before or after the arc: no jump.
  EXPECT_EQ(f[kLegPrevJump], 0.0f);
  EXPECT_EQ(f[kLegNextJump], 0.0f);

  // Angles about the centre: Δ from the first to the last point, α_i between neighbours.
  auto at = [&](std::size_t i) { return Eigen::Vector2d(points.point_m[segments.data(0)[i]] - centre); };
  auto central = [&](std::size_t i, std::size_t j) {
    const Eigen::Vector2d a = at(i), b = at(j);
    return std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
  };
  const double span = central(0, n - 1);
  const double nd = static_cast<double>(n);
  EXPECT_NEAR(f[kLegWidth], 2.0 * r * std::sin(span / 2.0), 1e-6);
  EXPECT_NEAR(f[kLegBoundaryLength], r * span, 1e-2 * r * span);  // chords ≈ the arc
  // Inscribed angle on a circle: π − Δ/2 at every interior point, so its spread is ~0 apart
  // from the divisions by n.
  const double inscribed = kPi - span / 2.0;
  EXPECT_NEAR(f[kLegIav], (nd - 2.0) * inscribed / nd, 1e-5);
  const double expected_std_iav =
      std::sqrt(((nd - 2.0) * inscribed * inscribed - std::pow((nd - 2.0) * inscribed, 2) / nd) / (nd - 1.0));
  EXPECT_NEAR(f[kLegStdIav], expected_std_iav, 1e-4);
  // Each triple turns by π + (α_i + α_{i+1})/2 measured from the later to the earlier point, and
  // its circumradius is r: ang_diff = Σθ / n, mean curvature = (n − 2) / (n·r).
  double ang_sum = 0.0;
  for (std::size_t i = 0; i + 2 < n; ++i) ang_sum += kPi + central(i, i + 2) / 2.0;
  EXPECT_NEAR(f[kLegAngDiff], ang_sum / nd, 1e-4);
  EXPECT_NEAR(f[kLegMeanCurvature], (nd - 2.0) / (nd * r), 1e-2);
}

TEST(LegFeaturesTest, StraightLineHasNoLinearityResidualAndNoCircle) {
  // A wall 2 m ahead from y = -0.2 to 0.2.
  const LaserScan scan = test::render({}, {{{2.0, -0.2}, {2.0, 0.2}}});
  const LegSegments segments = segment_scan(scan);
  ASSERT_EQ(segments.size(), 1u);
  ScanPoints points;
  to_points(scan, points);
  const std::size_t n = segments.count(0);
  const LegFeatureVector f = leg_features(points, segments.data(0), n);
  EXPECT_LT(f[kLegLinearity], 1e-10);
  EXPECT_EQ(f[kLegRadius], kLegMaxRadiusM);
  EXPECT_EQ(f[kLegCircularity], 0.0f);
  EXPECT_NEAR(f[kLegMeanCurvature], 0.0, 1e-2);  // float ranges: ~1e-7 m of noise (a leg: ~15)
  // The width is the distance between the outermost returns, within one beam spacing of 0.4 m.
  const double first_y = points.point_m[segments.data(0)[0]].y();
  const double last_y = points.point_m[segments.data(0)[n - 1]].y();
  EXPECT_NEAR(f[kLegWidth], last_y - first_y, 1e-6);
  EXPECT_NEAR(f[kLegWidth], 0.4, 2.0 * 0.25 * kDeg * 2.0);
  EXPECT_NEAR(f[kLegBoundaryLength], f[kLegWidth], 1e-6);
  // Evenly spaced points: constant steps, no boundary irregularity beyond the n/(n−1) quirk.
  EXPECT_LT(f[kLegBoundaryRegularity], 2e-3);
  // Inscribed angle of a line: π at every interior point.
  const double nd = static_cast<double>(n);
  EXPECT_NEAR(f[kLegIav], (nd - 2.0) * kPi / nd, 1e-4);
}

TEST(LegFeaturesTest, JumpDistancesMeasureToTheRawNeighbours) {
  // Index 0: a point 0.5 m behind; 1..5: the segment; 6: not a measurement; 7: another point.
  std::vector<Eigen::Vector2d> p = {{2.5, 0.0}, {2.0, 0.0}, {2.0, 0.01}, {2.0, 0.02},
                                    {2.0, 0.03}, {2.0, 0.04}, {0.0, 0.0}, {1.0, 0.06}};
  ScanPoints points = points_of(p);
  points.valid[6] = 0;
  LegFeatureVector f = features_of(points, iota(5, 1));
  EXPECT_NEAR(f[kLegPrevJump], 0.5, 1e-9);
  EXPECT_EQ(f[kLegNextJump], 0.0f);  // its successor is not a measurement
  points.valid[6] = 1;
  points.point_m[6] = {2.0, 0.34};
  f = features_of(points, iota(5, 1));
  EXPECT_NEAR(f[kLegNextJump], 0.3, 1e-6);
  // The first segment of a scan has no predecessor.
  f = features_of(points, iota(5, 0));
  EXPECT_EQ(f[kLegPrevJump], 0.0f);
  EXPECT_NEAR(f[kLegNextJump], (p[4] - points.point_m[5]).norm(), 1e-9);
}

TEST(LegFeaturesTest, MatchesTheOriginalFormulasOnRandomSegments) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // Noisy arcs, lines and blobs of 5–40 points, 0.5–6 m away.
    const std::size_t n = 5 + static_cast<std::size_t>(u(rng) * 35);
    const double range = 0.5 + 5.5 * u(rng);
    const double radius = 0.03 + 0.5 * u(rng);
    const double bearing = (u(rng) - 0.5) * 2.0;
    const Eigen::Vector2d c = range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    std::vector<Eigen::Vector2d> pts;
    for (std::size_t i = 0; i < n; ++i) {
      const double a = bearing + kPi + (static_cast<double>(i) / static_cast<double>(n - 1) - 0.5) * 2.0;
      const double noise = 0.005 * (u(rng) - 0.5);
      pts.push_back(c + (radius + noise) * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    const LegFeatureVector got = features_of(points_of(pts), iota(n));
    const LegFeatureVector want = original_features(pts);
    for (std::size_t k = 0; k < kLegFeatureCount; ++k) {
      if (k == kLegPrevJump || k == kLegNextJump) continue;  // the oracle has no neighbours
      // Float arithmetic in the original: relative 1e-3, and an absolute floor for the
      // quantities that are differences of nearly equal numbers.
      const double tolerance = 2e-3 * std::abs(want[k]) + (k == kLegCircularity || k == kLegLinearity ? 1e-6 : 1e-4);
      EXPECT_NEAR(got[k], want[k], tolerance) << leg_feature_name(k) << ", trial " << trial << ", n " << n;
    }
  }
}

TEST(LegFeaturesTest, DegenerateSegmentsGetFiniteNeutralValues) {
  auto finite = [](const LegFeatureVector& f) {
    return std::all_of(f.begin(), f.end(), [](float v) { return std::isfinite(v); });
  };
  const ScanPoints same = points_of(std::vector<Eigen::Vector2d>(6, Eigen::Vector2d(1.0, 1.0)));
  const LegFeatureVector empty = leg_features(same, nullptr, 0);
  EXPECT_TRUE(std::all_of(empty.begin(), empty.end(), [](float v) { return v == 0.0f; }));
  for (std::size_t n = 1; n <= 6; ++n) {
    const LegFeatureVector f = features_of(same, iota(n));
    EXPECT_TRUE(finite(f)) << n << " identical points";
    EXPECT_EQ(f[kLegStd], 0.0f);
    EXPECT_EQ(f[kLegWidth], 0.0f);
    EXPECT_EQ(f[kLegIav], 0.0f);
  }
  const ScanPoints two = points_of({{1.0, 0.0}, {1.0, 0.05}});
  const LegFeatureVector f2 = features_of(two, iota(2));
  EXPECT_TRUE(finite(f2));
  EXPECT_NEAR(f2[kLegBoundaryLength], 0.05, 1e-9);
  EXPECT_NEAR(f2[kLegWidth], 0.05, 1e-9);
  // Repeated points inside a segment (zero-length steps).
  const ScanPoints repeated = points_of({{1.0, 0.0}, {1.0, 0.0}, {1.0, 0.01}, {1.0, 0.01}, {1.01, 0.02}});
  EXPECT_TRUE(finite(features_of(repeated, iota(5))));
}

TEST(LegSegmentationTest, SplitsAtJumpsAndKeepsScanOrder) {
  // Two legs 0.3 m apart 2 m ahead and a wall behind them at 4 m.
  const LaserScan scan = test::render({{{2.0, -0.15}, 0.06}, {{2.0, 0.15}, 0.06}}, {{{4.0, -1.0}, {4.0, 1.0}}});
  const LegSegments s = segment_scan(scan);
  // Right leg, left leg in scan (counter-clockwise) order; the wall, cut into three by the legs'
  // shadows, comes out by its first index: below, between and above the legs.
  ASSERT_EQ(s.size(), 5u);
  ScanPoints points;
  to_points(scan, points);
  auto mean = [&](std::size_t k) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < s.count(k); ++i) m += points.point_m[s.data(k)[i]];
    return Eigen::Vector2d(m / static_cast<double>(s.count(k)));
  };
  std::vector<std::size_t> legs, walls;
  for (std::size_t k = 0; k < s.size(); ++k) (mean(k).x() < 3.0 ? legs : walls).push_back(k);
  ASSERT_EQ(legs.size(), 2u);
  ASSERT_EQ(walls.size(), 3u);
  EXPECT_LT(mean(legs[0]).y(), 0.0);
  EXPECT_GT(mean(legs[1]).y(), 0.0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_TRUE(std::is_sorted(s.data(k), s.data(k) + s.count(k)));
    if (k > 0) {
      EXPECT_LT(s.data(k - 1)[0], s.data(k)[0]);  // by seed index
    }
  }
  // Every return of the legs is in its leg's segment.
  std::size_t leg_returns = 0;
  for (std::size_t i = 0; i < points.size(); ++i) leg_returns += points.valid[i] != 0 && points.range_m[i] < 3.0;
  EXPECT_EQ(s.count(legs[0]) + s.count(legs[1]), leg_returns);
}

TEST(LegSegmentationTest, DropsSegmentsBelowTheMinimumSize) {
  // A 1-cm pole 2 m ahead gives ~2 returns; a leg gives ~27.
  const LaserScan scan = test::render({{{2.0, 0.0}, 0.01}, {{2.0, 1.0}, 0.06}});
  EXPECT_EQ(segment_scan(scan).size(), 1u);
  LegSegmentationOptions all;
  all.min_points = 1;
  const LegSegments s = segment_scan(scan, all);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_LT(s.count(0), 5u);
  EXPECT_TRUE(s.count(1) >= 5u);
}

TEST(LegSegmentationTest, BridgesAMissingReturnAndASmallOccluder) {
  LaserScan scan = test::render({{{2.0, 0.0}, 0.1}});
  ASSERT_EQ(segment_scan(scan).size(), 1u);
  // One return lost in the middle of the arc: the look-ahead (6 steps at 2 m) steps over it.
  std::size_t middle = 0;
  for (std::size_t i = 0; i < scan.range_m.size(); ++i) {
    if (std::abs(scan.angle_rad(i)) < 0.5 * scan.angle_increment_rad) middle = i;
  }
  ASSERT_FALSE(std::isnan(scan.range_m[middle]));
  scan.range_m[middle] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(segment_scan(scan).size(), 1u);
  // A 5-mm wire at 1 m in front of the arc hides two returns; nearer samples do not stop the
  // walk, so the arc stays whole and the wire is a segment of its own.
  const LaserScan occluded = test::render({{{2.0, 0.0}, 0.1}, {{1.0, 0.0}, 0.005}});
  LegSegmentationOptions all;
  all.min_points = 1;
  const LegSegments s = segment_scan(occluded, all);
  ASSERT_EQ(s.size(), 2u);
  std::size_t arc = 0, wire = 0;
  for (float r : occluded.range_m) {
    if (std::isnan(r)) continue;
    (r > 1.5f ? arc : wire) += 1;
  }
  ASSERT_GE(wire, 2u);
  EXPECT_EQ(s.count(0), arc);
  EXPECT_EQ(s.count(1), wire);
}

TEST(LegSegmentationTest, FarReturnsDoNotConnectAsCoded) {
  // expand = ⌊asin(0.06 / r) / 0.25°⌋ < 2 beyond ~6.9 m: a wall at 8 m gives no segment (every
  // return alone), one at 5 m does.
  EXPECT_EQ(segment_scan(test::render({}, {{{8.0, -1.0}, {8.0, 1.0}}})).size(), 0u);
  EXPECT_EQ(segment_scan(test::render({}, {{{5.0, -1.0}, {5.0, 1.0}}})).size(), 1u);
}

TEST(LegSegmentationTest, RangesOutsideTheSensorLimitsAreNotSamples) {
  LaserScan scan = test::render({{{2.0, 0.0}, 0.1}});
  scan.max_range_m = 1.5f;
  EXPECT_EQ(segment_scan(scan).size(), 0u);
  scan.max_range_m = 30.0f;
  scan.min_range_m = 2.5f;
  EXPECT_EQ(segment_scan(scan).size(), 0u);
  LaserScan no_increment = test::render({{{2.0, 0.0}, 0.1}});
  no_increment.angle_increment_rad = 0.0;
  EXPECT_EQ(segment_scan(no_increment).size(), 0u);
  EXPECT_EQ(segment_scan(LaserScan{}).size(), 0u);
}

}  // namespace
}  // namespace motl
