#include "motl/core/adaptive_clustering.hpp"

#include <algorithm>
#include <numeric>

namespace motl {

AdaptiveClusterer::AdaptiveClusterer(AdaptiveClusteringOptions options) : options_(std::move(options)) {
  double boundary_m = 0.0;
  for (const float width_m : options_.ring_widths_m) {
    boundary_m += static_cast<double>(width_m);
    boundaries_sq_.push_back(static_cast<float>(boundary_m * boundary_m));
  }
}

int AdaptiveClusterer::ring_of(const Eigen::Vector3f& p) const {
  // The original's d2 = x²+y²+z², in float.
  float d2 = p.x() * p.x();
  d2 += p.y() * p.y();
  d2 += p.z() * p.z();
  if (!(d2 > 0.0f)) return -1;
  for (std::size_t j = 0; j < boundaries_sq_.size(); ++j) {
    if (d2 <= boundaries_sq_[j]) return static_cast<int>(j);
  }
  return -1;
}

float AdaptiveClusterer::tolerance_m(int ring) const {
  return static_cast<float>(static_cast<double>(options_.tolerance_step_m) * (ring + 1));
}

void AdaptiveClusterer::cluster(const std::vector<Eigen::Vector3f>& points, Clusters& out,
                                ClusteringMethod method) {
  out.clear();
  const std::size_t rings = boundaries_sq_.size();
  // Counting sort of the points by ring, keeping ascending point order inside each ring so the
  // per-ring clusters come out canonical.
  ring_.resize(points.size());
  ring_start_.assign(rings + 1, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ring_[i] = ring_of(points[i]);
    if (ring_[i] >= 0) ++ring_start_[static_cast<std::size_t>(ring_[i]) + 1];
  }
  std::partial_sum(ring_start_.begin(), ring_start_.end(), ring_start_.begin());
  members_.resize(ring_start_[rings]);
  order_.assign(ring_start_.begin(), ring_start_.end() - 1);  // fill positions
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (ring_[i] >= 0) members_[order_[static_cast<std::size_t>(ring_[i])]++] = static_cast<std::uint32_t>(i);
  }

  unordered_.clear();
  for (std::size_t r = 0; r < rings; ++r) {
    const EuclideanClusteringParams params{tolerance_m(static_cast<int>(r)), options_.min_cluster_points,
                                           options_.max_cluster_points};
    const std::uint32_t* subset = members_.data() + ring_start_[r];
    const std::size_t count = ring_start_[r + 1] - ring_start_[r];
    if (method == ClusteringMethod::kGrid) {
      clusterer_.cluster(points, subset, count, params, unordered_);
    } else {
      cluster_euclidean_pcl(points, subset, count, params, unordered_);
    }
  }

  // Each ring's clusters are canonical; interleave the rings by smallest index.
  order_.resize(unordered_.size());
  std::iota(order_.begin(), order_.end(), std::uint32_t{0});
  std::sort(order_.begin(), order_.end(),
            [this](std::uint32_t a, std::uint32_t b) { return *unordered_.begin(a) < *unordered_.begin(b); });
  out.indices.reserve(unordered_.indices.size());
  for (const std::uint32_t k : order_) {
    out.indices.insert(out.indices.end(), unordered_.begin(k), unordered_.end(k));
    out.offsets.push_back(static_cast<std::uint32_t>(out.indices.size()));
  }
  if (options_.merge_ring_splits) merge_ring_splits(points, out);
}

}  // namespace motl
