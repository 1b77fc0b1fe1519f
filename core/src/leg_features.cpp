#include "motl/core/leg_features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motl {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Counter-clockwise angle from a to b in [0, 2π) (leg_detector's atan2(B, A): its division of
// both by |b|² does not change the angle); 0 when either vector has zero length, where the
// original divides 0 by 0.
double ccw_angle(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double cross = a.x() * b.y() - a.y() * b.x();
  const double dot = a.dot(b);
  if (cross == 0.0 && dot == 0.0) return 0.0;
  double th = std::atan2(cross, dot);
  if (th < 0.0) th += 2.0 * kPi;
  return th;
}

double safe_sqrt(double v) { return v > 0.0 ? std::sqrt(v) : 0.0; }

// Component-wise median as leg_detector computes it: mean of the two middle values.
double median(std::vector<double>& v) {
  const std::size_t n = v.size();
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(n - 1) / 2] + v[n / 2]);
}

}  // namespace

void to_points(const LaserScan& scan, ScanPoints& out) {
  const std::size_t n = scan.range_m.size();
  out.point_m.assign(n, Eigen::Vector2d::Zero());
  out.range_m.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.valid.assign(n, 0);
  const double min_m = scan.min_range_m;
  const double max_m = scan.max_range_m > 0.0f ? static_cast<double>(scan.max_range_m)
                                               : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = scan.range_m[i];
    // Sample::Extract: range_min < r < range_max (false for NaN).
    if (!(r > min_m && r < max_m)) continue;
    const double a = scan.angle_rad(i);
    out.point_m[i] = Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    out.range_m[i] = r;
    out.valid[i] = 1;
  }
}

void segment_scan(const LaserScan& scan, const ScanPoints& points, const LegSegmentationOptions& options,
                  LegSegments& out) {
  out.clear();
  const std::size_t n = points.size();
  const double increment = std::abs(scan.angle_increment_rad);
  if (n == 0 || !(increment > 0.0)) return;
  const double thresh = options.connection_threshold_m;
  constexpr std::int64_t kEnd = -1;

  // The samples left, as a doubly linked list in index order (the original's ordered SampleSet).
  std::vector<std::int64_t> next(n, kEnd), prev(n, kEnd);
  std::int64_t head = kEnd;
  std::int64_t last = kEnd;
  for (std::size_t i = 0; i < n; ++i) {
    if (points.valid[i] == 0) continue;
    const auto si = static_cast<std::int64_t>(i);
    if (last == kEnd) {
      head = si;
    } else {
      next[last] = si;
      prev[i] = last;
    }
    last = si;
  }
  auto erase = [&](std::int64_t s) {
    if (prev[s] != kEnd) next[prev[s]] = next[s]; else head = next[s];
    if (next[s] != kEnd) prev[next[s]] = prev[s];
  };

  std::vector<std::uint32_t> queue;
  while (head != kEnd) {
    // A new segment seeded by the first sample left.
    queue.clear();
    queue.push_back(static_cast<std::uint32_t>(head));
    erase(head);
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const std::uint32_t q = queue[qi];
      const double r_q = points.range_m[q];
      // expand = (int)(asin(thresh / r) / |angle_increment|), asin's argument clamped to 1.
      const double ratio = std::min(1.0, thresh / r_q);
      const double expand_d = std::asin(ratio) / increment;
      const auto expand = static_cast<std::int64_t>(std::min(expand_d, static_cast<double>(n)));
      for (std::int64_t s = head; s != kEnd && s < static_cast<std::int64_t>(q) + expand; s = next[s]) {
        if (points.range_m[s] - r_q > thresh) break;
        if ((points.point_m[q] - points.point_m[s]).norm() < thresh) {
          queue.push_back(static_cast<std::uint32_t>(s));
          erase(s);
          break;
        }
      }
    }
    if (queue.size() < options.min_points) continue;  // removeLessThan
    std::sort(queue.begin(), queue.end());
    out.indices.insert(out.indices.end(), queue.begin(), queue.end());
    out.begin.push_back(static_cast<std::uint32_t>(out.indices.size()));
  }
}

LegSegments segment_scan(const LaserScan& scan, const LegSegmentationOptions& options) {
  ScanPoints points;
  to_points(scan, points);
  LegSegments out;
  segment_scan(scan, points, options, out);
  return out;
}

const char* leg_feature_name(std::size_t index) {
  static constexpr const char* kNames[kLegFeatureCount] = {
      "std",        "avg_median_dev", "prev_jump",       "next_jump",     "width",
      "linearity",  "circularity",    "radius",          "boundary_length", "ang_diff",
      "mean_curvature", "boundary_regularity", "iav",    "std_iav"};
  return index < kLegFeatureCount ? kNames[index] : "unknown";
}

LegFeatureVector leg_features(const ScanPoints& points, const std::uint32_t* indices, std::size_t count) {
  LegFeatureVector f{};
  if (count == 0) return f;
  const double n = static_cast<double>(count);
  auto p = [&](std::size_t i) -> const Eigen::Vector2d& { return points.point_m[indices[i]]; };

  // Mean and component-wise median.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<double> xs(count), ys(count);
  for (std::size_t i = 0; i < count; ++i) {
    mean += p(i);
    xs[i] = p(i).x();
    ys[i] = p(i).y();
  }
  mean /= n;
  const Eigen::Vector2d med(median(xs), median(ys));

  // f2 std, f3 average deviation from the median; the scatter matrix for f7 and f8.
  double sum_sq = 0.0;
  double sum_med = 0.0;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  Eigen::Vector2d cubic = Eigen::Vector2d::Zero();  // Σ q |q|², for the circle fit
  double sum_q2 = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector2d q = p(i) - mean;
    const double q2 = q.squaredNorm();
    sum_sq += q2;
    sum_med += (p(i) - med).norm();
    sxx += q.x() * q.x();
    sxy += q.x() * q.y();
    syy += q.y() * q.y();
    cubic += q * q2;
    sum_q2 += q2;
  }
  f[kLegStd] = static_cast<float>(count > 1 ? std::sqrt(sum_sq / (n - 1.0)) : 0.0);
  f[kLegAvgMedianDev] = static_cast<float>(sum_med / n);

  // f4, f5 jump distances to the raw neighbours in the scan.
  const std::uint32_t first = indices[0];
  const std::uint32_t last = indices[count - 1];
  if (first > 0 && points.valid[first - 1] != 0) {
    f[kLegPrevJump] = static_cast<float>((p(0) - points.point_m[first - 1]).norm());
  }
  if (last + 1 < points.size() && points.valid[last + 1] != 0) {
    f[kLegNextJump] = static_cast<float>((p(count - 1) - points.point_m[last + 1]).norm());
  }

  // f6 width.
  f[kLegWidth] = static_cast<float>((p(0) - p(count - 1)).norm());

  // f7 linearity = σ₂² of the centred points = the smaller eigenvalue of the scatter matrix
  // (det / λmax: no cancellation for nearly collinear points).
  const double half_trace = 0.5 * (sxx + syy);
  const double disc = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  const double lambda_max = half_trace + disc;
  const double det = sxx * syy - sxy * sxy;
  const double lambda_min = lambda_max > 0.0 ? std::max(0.0, det) / lambda_max : 0.0;
  f[kLegLinearity] = static_cast<float>(lambda_min);

  // f8 circularity, f9 radius: the Kåsa fit on centred points. With Σq = 0 its normal equations
  // split into S·c = ½ Σ q|q|² for the centre offset c and c'' = −mean|q|², so
  // r_c² = |c|² + mean|q|². Collinear points (S singular) have no circle.
  if (count >= 3 && lambda_max > 0.0 && lambda_min > 1e-10 * lambda_max) {
    const Eigen::Vector2d rhs = 0.5 * cubic;
    const Eigen::Vector2d offset((syy * rhs.x() - sxy * rhs.y()) / det, (sxx * rhs.y() - sxy * rhs.x()) / det);
    const double rc = std::sqrt(offset.squaredNorm() + sum_q2 / n);
    const Eigen::Vector2d centre = mean + offset;
    double circularity = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      const double d = rc - (p(i) - centre).norm();
      circularity += d * d;
    }
    f[kLegCircularity] = static_cast<float>(circularity);
    f[kLegRadius] = static_cast<float>(std::min(rc, static_cast<double>(kLegMaxRadiusM)));
  } else {
    f[kLegCircularity] = 0.0f;
    f[kLegRadius] = count >= 3 ? kLegMaxRadiusM : 0.0f;
  }

  // f10 boundary length, f11 boundary regularity.
  double boundary = 0.0;
  double boundary_sq = 0.0;
  for (std::size_t i = 0; i + 1 < count; ++i) {
    const double l = (p(i + 1) - p(i)).norm();
    boundary += l;
    boundary_sq += l * l;
  }
  f[kLegBoundaryLength] = static_cast<float>(boundary);
  f[kLegBoundaryRegularity] =
      static_cast<float>(count > 1 ? safe_sqrt((boundary_sq - boundary * boundary / n) / (n - 1.0)) : 0.0);

  // f13 mean angular difference, f12 mean curvature, over the triples (p_i, m, p_{i+2}).
  double ang_diff = 0.0;
  double curvature = 0.0;
  for (std::size_t i = 0; i + 2 < count; ++i) {
    const Eigen::Vector2d& m = p(i + 1);
    const Eigen::Vector2d l = p(i + 2) - m;
    const Eigen::Vector2d r = p(i) - m;
    const double th = ccw_angle(l, r);
    ang_diff += th / n;
    const double denominator = l.norm() * r.norm() * (p(i + 2) - p(i)).norm();
    if (denominator > 0.0) {
      const double area = 0.5 * std::abs(l.x() * r.y() - l.y() * r.x());
      const double term = 4.0 * area / (denominator * n);
      curvature += th > 0.0 ? term : -term;
    }
  }
  f[kLegAngDiff] = static_cast<float>(ang_diff);
  f[kLegMeanCurvature] = static_cast<float>(curvature);

  // Inscribed angles at the interior points, between the segment's two ends.
  double sum_iav = 0.0;
  double sum_iav_sq = 0.0;
  for (std::size_t i = 1; i + 1 < count; ++i) {
    const double th = ccw_angle(p(0) - p(i), p(count - 1) - p(i));
    sum_iav += th;
    sum_iav_sq += th * th;
  }
  f[kLegIav] = static_cast<float>(sum_iav / n);
  f[kLegStdIav] = static_cast<float>(count > 1 ? safe_sqrt((sum_iav_sq - sum_iav * sum_iav / n) / (n - 1.0)) : 0.0);
  return f;
}

}  // namespace motl
