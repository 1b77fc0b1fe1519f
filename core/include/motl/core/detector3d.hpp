#pragma once
// The 3D detection stage of Yan et al. (IROS 2018 §III-A): one revolution in, the clusters that
// are candidate people (and the rest, which are negative samples) out, each with its 61-D
// features. Classification is not here: the 3D detection thread classifies the human-sized
// clusters with the current SVM.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "motl/core/adaptive_clustering.hpp"
#include "motl/core/cluster_features.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/height_filter.hpp"
#include "motl/core/lidar_point.hpp"
#include "motl/core/volume_filter.hpp"

namespace motl {

struct Detection3dOptions {
  HeightFilterOptions height;
  AdaptiveClusteringOptions clustering;
  VolumeFilterOptions volume;
};

struct Cluster3d {
  std::vector<std::uint32_t> point_indices;  // into Revolution::points, ascending
  Box3 box;                                  // robot frame, axis-aligned
  Eigen::Vector3f centroid_m = Eigen::Vector3f::Zero();  // robot frame, mean of the points
  FeatureVector features{};                  // cluster_features.hpp layout
  bool human_sized = false;                  // passed the volume filter
};

// Owned by one thread (the 3D detection thread): holds scratch buffers reused per revolution.
class Detector3d {
 public:
  explicit Detector3d(Detection3dOptions options = {});

  // Clusters of `revolution` in canonical order (ascending smallest point index). The reference
  // stays valid until the next call.
  const std::vector<Cluster3d>& detect(const Revolution& revolution);

  // The intermediate results of the last detect(), for benchmarks and diagnostics.
  const FilteredCloud& filtered() const { return filtered_; }
  const Clusters& clusters() const { return clusters_; }  // indices into filtered()
  const Detection3dOptions& options() const { return options_; }

 private:
  Detection3dOptions options_;
  AdaptiveClusterer clusterer_;
  FilteredCloud filtered_;
  Clusters clusters_;
  std::vector<Eigen::Vector3f> gathered_robot_m_;
  std::vector<float> gathered_range_m_;
  std::vector<std::uint8_t> gathered_intensity_;
  std::vector<Cluster3d> out_;
};

// Convenience for tests and tools: a fresh Detector3d per call.
std::vector<Cluster3d> detect_clusters(const Revolution& revolution, const Detection3dOptions& options);

}  // namespace motl
