#include "motl/core/cluster_features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motl {

FeatureVector compute_features(const ClusterPoints& cluster) {
  FeatureVector f{};
  const std::size_t n = cluster.count;
  if (n == 0) return f;
  const double inv_n = 1.0 / static_cast<double>(n);

  // f1, f2 and the centroid.
  f[kFeatNumPoints] = static_cast<float>(n);
  float min_range_m = std::numeric_limits<float>::infinity();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    min_range_m = std::min(min_range_m, cluster.range_m[i]);
    centroid += cluster.robot_m[i].cast<double>();
  }
  centroid *= inv_n;
  f[kFeatMinRange] = min_range_m;

  // Viewing frame: rotate by −bearing about z, around the centroid.
  const double bearing = (centroid.x() == 0.0 && centroid.y() == 0.0) ? 0.0 : std::atan2(centroid.y(), centroid.x());
  const double c = std::cos(bearing);
  const double s = std::sin(bearing);
  const auto to_view = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3d d = p.cast<double>() - centroid;
    return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  };

  // f3: covariance (1/N) Σ q·qᵀ. f4: inertia (1/N) Σ (|q|²·I − q·qᵀ).
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double z_min = std::numeric_limits<double>::infinity();
  double z_max = -z_min;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = to_view(cluster.robot_m[i]);
    cov.noalias() += q * q.transpose();
    z_min = std::min(z_min, q.z());
    z_max = std::max(z_max, q.z());
  }
  cov *= inv_n;
  const Eigen::Matrix3d inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  constexpr int kUpper[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (std::size_t e = 0; e < 6; ++e) {
    f[kFeatCovariance + e] = static_cast<float>(cov(kUpper[e][0], kUpper[e][1]));
    f[kFeatInertia + e] = static_cast<float>(inertia(kUpper[e][0], kUpper[e][1]));
  }

  // f8: per slab, the extent along depth (x) and width (y).
  const double slab_m = (z_max - z_min) / static_cast<double>(kSliceCount);
  if (slab_m > 0.0) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double lo_x[kSliceCount], hi_x[kSliceCount], lo_y[kSliceCount], hi_y[kSliceCount];
    std::fill(lo_x, lo_x + kSliceCount, kInf);
    std::fill(lo_y, lo_y + kSliceCount, kInf);
    std::fill(hi_x, hi_x + kSliceCount, -kInf);
    std::fill(hi_y, hi_y + kSliceCount, -kInf);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d q = to_view(cluster.robot_m[i]);
      const auto j = std::min(kSliceCount - 1, static_cast<std::size_t>((q.z() - z_min) / slab_m));
      lo_x[j] = std::min(lo_x[j], q.x());
      hi_x[j] = std::max(hi_x[j], q.x());
      lo_y[j] = std::min(lo_y[j], q.y());
      hi_y[j] = std::max(hi_y[j], q.y());
    }
    for (std::size_t j = 0; j < kSliceCount; ++j) {
      if (lo_x[j] > hi_x[j]) continue;  // empty slab
      f[kFeatSlices + 2 * j] = static_cast<float>(hi_x[j] - lo_x[j]);
      f[kFeatSlices + 2 * j + 1] = static_cast<float>(hi_y[j] - lo_y[j]);
    }
  }

  // f9: histogram over [0, 256), mean, population standard deviation.
  double sum = 0.0;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned value = cluster.intensity[i];
    f[kFeatHistogram + value * kHistogramBins / 256u] += 1.0f;
    sum += value;
    sum_sq += static_cast<double>(value) * value;
  }
  for (std::size_t b = 0; b < kHistogramBins; ++b) {
    f[kFeatHistogram + b] = static_cast<float>(static_cast<double>(f[kFeatHistogram + b]) * inv_n);
  }
  const double mean = sum * inv_n;
  f[kFeatIntensityMean] = static_cast<float>(mean);
  f[kFeatIntensityStd] = static_cast<float>(std::sqrt(std::max(0.0, sum_sq * inv_n - mean * mean)));
  return f;
}

double horizontal_thickness_m(const FeatureVector& f) {
  const double xx = f[kFeatCovariance], xy = f[kFeatCovariance + 1], yy = f[kFeatCovariance + 3];
  const double mean = 0.5 * (xx + yy);
  const double spread = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
  const double smaller = mean - spread;
  if (!std::isfinite(smaller)) return 0.0;
  return std::sqrt(std::max(0.0, smaller));
}

}  // namespace motl
