#pragma once
// The 2D-LiDAR leg detector's front end (Arras, Martínez Mozos, Burgard ICRA 2007, as the ROS
// `leg_detector` of wg-perception/people implements it): a LaserScan is cut into segments of
// connected returns, and each segment is described by 14 geometric features. The classifier
// (leg_classifier.hpp) and the detector (leg_detector.hpp) sit on top.
//
// Points are in the sensor frame of the scan (laser_scan.hpp): p = r·(cos θ, sin θ), metres.
// Pure functions; thread-safe.
//
// Segmentation, as leg_detector's ScanProcessor::splitConnected(thresh) + removeLessThan(5):
// - A range is a sample when it is finite and min_range_m < r < max_range_m (max_range_m <= 0:
//   no upper bound). NaN (no measurement) is never a sample.
// - Region growing in scan order. The seed of a segment is the lowest-index sample left. For each
//   sample q of the growing segment (in the order they joined), the samples left are walked in
//   index order while index < idx(q) + expand(q), expand(q) = ⌊asin(thresh / r_q) / |Δθ|⌋
//   (asin's argument clamped to 1). The walk stops at the first sample farther than
//   r_q + thresh; it adds the first sample whose Euclidean distance to q is below thresh (and
//   stops); nearer samples that are not close enough are stepped over, so a segment can bridge a
//   small foreground occluder, which then forms its own segment.
// - As coded, expand is truncated to an integer: at the UTM-30LX's 0.25° steps and thresh 6 cm,
//   expand < 2 beyond r ≈ 6.9 m, so a sample there cannot join its successor and far-away
//   segments all fall under the minimum size (which, at 5 points, already ends a 12-cm leg at
//   about 5.5 m).
// - Segments with fewer than min_points samples are dropped (hard-coded 5 in the original,
//   whose min_points_per_group parameter is read but unused).
// - Output order: by seed index (each segment's indices ascending).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "motl/core/laser_scan.hpp"

namespace motl {

struct LegSegmentationOptions {
  double connection_threshold_m = 0.06;  // leg_detector's connection_threshold default
  std::size_t min_points = 5;            // removeLessThan(5)
};

// A scan in Cartesian sensor coordinates, one entry per range.
struct ScanPoints {
  std::vector<Eigen::Vector2d> point_m;  // (0, 0) where not valid
  std::vector<double> range_m;           // the range as double; NaN where not valid
  std::vector<std::uint8_t> valid;       // 1: a sample (see above)
  std::size_t size() const { return valid.size(); }
};
void to_points(const LaserScan& scan, ScanPoints& out);

// Segments as a flat list: segment k holds the scan indices indices[begin[k]] ..
// indices[begin[k + 1] - 1], ascending. begin has size() + 1 entries.
struct LegSegments {
  std::vector<std::uint32_t> indices;
  std::vector<std::uint32_t> begin{0};
  std::size_t size() const { return begin.size() - 1; }
  std::size_t count(std::size_t k) const { return begin[k + 1] - begin[k]; }
  const std::uint32_t* data(std::size_t k) const { return indices.data() + begin[k]; }
  void clear() {
    indices.clear();
    begin.assign(1, 0);
  }
};

// `points` must come from to_points(scan). Reuses `out`'s storage. A scan with
// angle_increment_rad == 0 gives no segments.
void segment_scan(const LaserScan& scan, const ScanPoints& points, const LegSegmentationOptions& options,
                  LegSegments& out);
// Convenience for tests and tools.
LegSegments segment_scan(const LaserScan& scan, const LegSegmentationOptions& options = {});

// ---- Features (leg_detector calcLegFeatures, in the order of its vector) -------------------
//
// p_1..p_n: the segment's points in scan order; p̄ their mean; p̃ the component-wise median
// (mean of the two middle values of each coordinate). The number of points is computed but not
// part of the vector (commented out in the original), and Arras' mean speed is not implemented;
// the ROS version adds two inscribed-angle features instead. Arras 2007's feature names in [].
inline constexpr std::size_t kLegFeatureCount = 14;
using LegFeatureVector = std::array<float, kLegFeatureCount>;
// Changes whenever the definition of any leg feature changes; stored in leg model files.
inline constexpr std::uint32_t kLegFeatureDefinitionId = 0x4C460001;  // "LF" v1

enum LegFeature : std::size_t {
  // sqrt(Σ‖p_i − p̄‖² / (n − 1)). [f2 standard deviation]
  kLegStd = 0,
  // Σ‖p_i − p̃‖ / n. [f3 mean average deviation from the median]
  kLegAvgMedianDev = 1,
  // ‖p_1 − q‖, q the scan point at idx(p_1) − 1; 0 when there is none or it is not a sample.
  // [f4 jump distance from the preceding segment]
  kLegPrevJump = 2,
  // ‖p_n − q‖, q the scan point at idx(p_n) + 1; 0 likewise. [f5 jump distance to the next]
  kLegNextJump = 3,
  // ‖p_1 − p_n‖. [f6 width]
  kLegWidth = 4,
  // Σ (U·W)[i][1]² of the SVD of the centred n×2 matrix = σ₂², the residual of the total
  // least-squares line (computed as the smaller eigenvalue of the 2×2 scatter matrix).
  // [f7 linearity]
  kLegLinearity = 5,
  // Least squares [xc, yc, c] of rows [−2x_i, −2y_i, 1]·u = −(x_i² + y_i²) (Kåsa fit, solved on
  // centred points: the same circle); r_c = sqrt(xc² + yc² − c);
  // Σ (r_c − ‖p_i − (xc, yc)‖)². [f8 circularity]
  kLegCircularity = 6,
  // r_c. [f9 radius]
  kLegRadius = 7,
  // Σ_{i<n} ‖p_{i+1} − p_i‖ (the original sums it inside the triple loop, so it gives 0 for
  // n = 2; the sum is the same for n >= 3). [f10 boundary length]
  kLegBoundaryLength = 8,
  // For each triple (p_i, m = p_{i+1}, p_{i+2}): θ = atan2(l × r, l · r) in [0, 2π) with
  // l = p_{i+2} − m, r = p_i − m, a × b = a_x·b_y − a_y·b_x (the counter-clockwise angle from l
  // to r); Σθ / n — divided by n, not by the n − 2 triples, as coded.
  // [f13 mean angular difference]
  kLegAngDiff = 9,
  // Σ over the triples of ±4·Area / (|l|·|r|·|p_{i+2} − p_i|) / n (+ when θ > 0, − when θ = 0,
  // as coded; the area, Heron's formula in the original, is computed as |l × r| / 2, the same
  // value without Heron's cancellation): 1 / circumradius summed, again divided by n.
  // [f12 mean curvature]
  kLegMeanCurvature = 10,
  // sqrt((Σ L_i² − (Σ L_i)² / n) / (n − 1)), L_i = ‖p_{i+1} − p_i‖ (n − 1 of them; n is the point
  // count, as coded). [f11 boundary regularity]
  kLegBoundaryRegularity = 11,
  // Inscribed angle: for each interior point m, θ = atan2(l × r, l · r) in [0, 2π) with
  // l = p_1 − m, r = p_n − m; Σθ / n (divided by n, not by the n − 2 angles, as coded).
  // (Xavier et al. 2005's inscribed angle variance)
  kLegIav = 12,
  // sqrt((Σθ² − (Σθ)² / n) / (n − 1)) over the same θ, as coded.
  kLegStdIav = 13,
};
const char* leg_feature_name(std::size_t index);

// Radius reported when the circle fit has no solution (collinear points): the limit of a nearly
// straight segment. Any larger fitted radius is also reported as this value.
inline constexpr float kLegMaxRadiusM = 1000.0f;

// Features of one segment. `indices` ascending, into `points` (from to_points). Degenerate
// segments get neutral values, never NaN or infinity: an empty segment gives all zeros; every
// division by n − 1, by a zero length or by a singular fit contributes 0 (circle: radius
// kLegMaxRadiusM, circularity 0); square roots of values that rounding made negative give 0.
LegFeatureVector leg_features(const ScanPoints& points, const std::uint32_t* indices, std::size_t count);

}  // namespace motl
