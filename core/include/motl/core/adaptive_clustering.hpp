#pragma once
// Adaptive clustering of Yan et al. (original-implementation notes §2, yzrobot object3d_detector):
// the cloud is cut into 14 nested range rings around the sensor and each ring is clustered
// independently with a Euclidean tolerance that grows with range, because the VLP-16's 2° vertical
// spacing opens up with distance (d = 2·r·tan(1°) ≈ 0.035·r: 0.1 m at 2.86 m, which is why the
// rings are about 2.86 m wide and the tolerance grows 0.1 m per ring).
//
// Range is the 3-D distance from the sensor, as in the original: ring j holds points with
// b_j² < x²+y²+z² ≤ b_{j+1}² (b_0 = 0, b_{j+1} = b_j + width_j, so 2, 5, 8, ..., 40 m), all in
// float. Points at the origin or beyond the last boundary belong to no ring. Ring i uses the
// tolerance (i+1)·tolerance_step_m. Clusters split by a ring boundary stay split (as in the
// paper's code); there is no merge step.
//
// One deliberate difference: the original skips a ring holding exactly min_cluster_points points
// (`indices.size() > cluster_size_min`); here such a ring is clustered like any other.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "motl/core/euclidean_clustering.hpp"

namespace motl {

struct AdaptiveClusteringOptions {
  std::vector<float> ring_widths_m = {2, 3, 3, 3, 3, 3, 3, 2, 3, 3, 3, 3, 3, 3};
  float tolerance_step_m = 0.1f;       // ring i: (i+1)·step
  std::uint32_t min_cluster_points = 5;
  std::uint32_t max_cluster_points = 30000;
  // Off by default, as the paper's code: when on, two clusters of adjacent rings whose closest
  // points are nearer than the outer ring's tolerance are merged into one (a person standing on
  // a ring boundary is otherwise cut in two; yzrobot/adaptive_clustering's devel branch merges
  // the same way). Merged clusters larger than max_cluster_points are not merged.
  bool merge_ring_splits = false;
};

enum class ClusteringMethod {
  kGrid,          // EuclideanClusterer: the production path
  kPclReference,  // cluster_euclidean_pcl: the oracle and baseline
};

// Thread-compatible: owns scratch buffers; use one instance per thread.
class AdaptiveClusterer {
 public:
  explicit AdaptiveClusterer(AdaptiveClusteringOptions options = {});

  // Clusters `points_sensor_m` (sensor frame, finite) ring by ring. `out` is replaced by all
  // rings' clusters, as indices into points_sensor_m, in canonical order (see Clusters).
  void cluster(const std::vector<Eigen::Vector3f>& points_sensor_m, Clusters& out,
               ClusteringMethod method = ClusteringMethod::kGrid);

  // Ring of a point (-1 for none), and its tolerance.
  int ring_of(const Eigen::Vector3f& point_sensor_m) const;
  float tolerance_m(int ring) const;
  std::size_t ring_count() const { return boundaries_sq_.size(); }
  const AdaptiveClusteringOptions& options() const { return options_; }

 private:
  // Post-pass of cluster() when options_.merge_ring_splits (ring_merge.cpp).
  void merge_ring_splits(const std::vector<Eigen::Vector3f>& points, Clusters& clusters) const;

  AdaptiveClusteringOptions options_;
  std::vector<float> boundaries_sq_;  // outer boundary of each ring, squared
  EuclideanClusterer clusterer_;
  std::vector<int> ring_;                  // per point
  std::vector<std::uint32_t> ring_start_;  // CSR of points by ring
  std::vector<std::uint32_t> members_;
  Clusters unordered_;
  std::vector<std::uint32_t> order_;
};

}  // namespace motl
