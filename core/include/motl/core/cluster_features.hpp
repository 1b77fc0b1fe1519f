#pragma once
// The 61-D feature vector of Yan et al. 2017 (IROS 2017, Table I; used unchanged by the IROS 2018
// paper): f1 number of points, f2 minimum range, f3 3-D covariance, f4 normalised moment of
// inertia, f8 slice feature, f9 intensity distribution. Layout of FeatureVector (0-based; the
// libsvm index is +1):
//
//   [0]       f1 number of points
//   [1]       f2 minimum distance from the sensor, metres
//   [2..7]    f3 covariance, upper entries xx xy xz yy yz zz, m²
//   [8..13]   f4 inertia tensor / N, same entries, m²
//   [14..33]  f8 10 slices bottom to top, each [depth Δx, width Δy], metres
//   [34..58]  f9 intensity histogram, 25 bins of 10.24 units over [0, 256), fractions of N
//   [59]      f9 intensity standard deviation (population)
//   [60]      f9 intensity mean
//
// Where the original code (original-implementation notes §3) departs from the paper we follow
// the paper, so the learned model is not compatible with the original pedestrian.model:
// - f2 is the distance, not its square.
// - f3, f4 and f8 are computed in the cluster's viewing frame: origin at the centroid, x along the
//   horizontal bearing from the robot to the centroid (depth), y across it (width), z up (robot
//   frame). The original takes the covariance of PCA-projected points around the sensor-frame
//   centroid (so f3 mostly encodes position) and slices in the sensor frame (so f8 depends on the
//   bearing). The viewing frame makes the shape features independent of where the cluster is while
//   keeping "up" and the sensor's line of sight, which is what separates people from walls.
// - f3 is the population covariance (1/N); f4 = (1/N)·Σ(|q|²·I − q·qᵀ) is normalised by N as its
//   name says (the original does not divide). Note f4 = trace(f3)·I − f3: redundant, kept for the
//   paper's layout.
// - f8 slices: the z extent cut into 10 equal slabs, a point in slab min(9, ⌊(z−z_min)/h⌋); empty
//   slab → 0, 0; all zeros when the cluster is flat (h = 0).
// - f9 histogram over the fixed range of the VLP-16's calibrated reflectivity, normalised (the
//   paper's "normalised 1D histogram"); the original bins raw counts over the cluster's own
//   [min, max], which discards the absolute reflectivity and is undefined when min = max.
// An empty cluster gives all zeros.

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "motl/core/detection.hpp"

namespace motl {

inline constexpr std::size_t kFeatNumPoints = 0;
inline constexpr std::size_t kFeatMinRange = 1;
inline constexpr std::size_t kFeatCovariance = 2;
inline constexpr std::size_t kFeatInertia = 8;
inline constexpr std::size_t kFeatSlices = 14;
inline constexpr std::size_t kSliceCount = 10;
inline constexpr std::size_t kFeatHistogram = 34;
inline constexpr std::size_t kHistogramBins = 25;
inline constexpr std::size_t kFeatIntensityStd = 59;
inline constexpr std::size_t kFeatIntensityMean = 60;
static_assert(kFeatIntensityMean + 1 == kFeatureCount, "feature layout must fill FeatureVector");

// One cluster's points, gathered contiguously by the caller (which owns the storage).
struct ClusterPoints {
  const Eigen::Vector3f* robot_m = nullptr;   // robot frame
  const float* range_m = nullptr;             // distance from the sensor
  const std::uint8_t* intensity = nullptr;
  std::size_t count = 0;
};

FeatureVector compute_features(const ClusterPoints& cluster);

// How far, root mean square, the cluster's points lie from their best-fit vertical plane: the
// square root of the smaller eigenvalue of f3's horizontal block (xx xy yy). A wall fragment is
// within the sensor's noise of one; a person's body is not. 0 for a non-finite covariance.
double horizontal_thickness_m(const FeatureVector& features);

}  // namespace motl
