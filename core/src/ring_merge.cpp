// The optional merge of clusters that a ring boundary split (AdaptiveClusteringOptions::
// merge_ring_splits). Only clusters of adjacent rings are candidates, only those whose boxes come
// within the tolerance of each other are compared point by point, and only their points near
// the shared boundary take part, so the pass costs little next to the clustering itself.

#include <algorithm>
#include <cmath>
#include <numeric>

#include "motl/core/adaptive_clustering.hpp"

namespace motl {

namespace {

struct Extent {
  int ring = -1;
  Eigen::Vector3f min_m, max_m;
};

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

void AdaptiveClusterer::merge_ring_splits(const std::vector<Eigen::Vector3f>& points, Clusters& clusters) const {
  const std::size_t n = clusters.size();
  if (n < 2) return;
  std::vector<Extent> extent(n);
  for (std::size_t k = 0; k < n; ++k) {
    extent[k].ring = ring_of(points[*clusters.begin(k)]);
    extent[k].min_m = extent[k].max_m = points[*clusters.begin(k)];
    for (const std::uint32_t* i = clusters.begin(k); i != clusters.end(k); ++i) {
      extent[k].min_m = extent[k].min_m.cwiseMin(points[*i]);
      extent[k].max_m = extent[k].max_m.cwiseMax(points[*i]);
    }
  }
  std::vector<std::size_t> parent(n), size(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  for (std::size_t k = 0; k < n; ++k) size[k] = clusters.points(k);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      if (extent[b].ring != extent[a].ring + 1) continue;  // a inner, b outer
      const float tolerance = tolerance_m(extent[b].ring);
      const Eigen::Vector3f gap = (extent[a].min_m - extent[b].max_m).cwiseMax(extent[b].min_m - extent[a].max_m);
      if ((gap.array() >= tolerance).any()) continue;
      const std::size_t ra = find_root(parent, a), rb = find_root(parent, b);
      if (ra == rb || size[ra] + size[rb] > options_.max_cluster_points) continue;
      // The boundary sphere between the two rings; only points within the tolerance of it can
      // be that close to a point of the other ring.
      const float boundary = std::sqrt(boundaries_sq_[static_cast<std::size_t>(extent[a].ring)]);
      const float threshold_sq = neighbour_threshold_sq(tolerance);
      bool close = false;
      for (const std::uint32_t* i = clusters.begin(a); i != clusters.end(a) && !close; ++i) {
        if (points[*i].norm() < boundary - tolerance) continue;
        for (const std::uint32_t* j = clusters.begin(b); j != clusters.end(b); ++j) {
          if (points[*j].norm() > boundary + tolerance) continue;
          if (squared_distance(points[*i], points[*j]) < threshold_sq) {
            close = true;
            break;
          }
        }
      }
      if (!close) continue;
      parent[rb] = ra;
      size[ra] += size[rb];
    }
  }
  // Rebuild in canonical order: members ascending, clusters by their smallest member.
  std::vector<std::vector<std::uint32_t>> merged(n);
  for (std::size_t k = 0; k < n; ++k) {
    auto& m = merged[find_root(parent, k)];
    m.insert(m.end(), clusters.begin(k), clusters.end(k));
  }
  std::vector<std::vector<std::uint32_t>> kept;
  for (auto& m : merged) {
    if (m.empty()) continue;
    std::sort(m.begin(), m.end());
    kept.push_back(std::move(m));
  }
  std::sort(kept.begin(), kept.end(), [](const auto& x, const auto& y) { return x.front() < y.front(); });
  clusters.clear();
  for (const auto& m : kept) {
    clusters.indices.insert(clusters.indices.end(), m.begin(), m.end());
    clusters.offsets.push_back(static_cast<std::uint32_t>(clusters.indices.size()));
  }
}

}  // namespace motl
