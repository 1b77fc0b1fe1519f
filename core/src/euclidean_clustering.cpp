#include "motl/core/euclidean_clustering.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace motl {

void canonicalize(Clusters& clusters) {
  const std::size_t n = clusters.size();
  for (std::size_t k = 0; k < n; ++k) {
    std::sort(clusters.indices.begin() + clusters.offsets[k], clusters.indices.begin() + clusters.offsets[k + 1]);
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Empty clusters (none are produced here) sort first, by position.
  const auto first = [&](std::size_t k) {
    return clusters.points(k) == 0 ? 0u : static_cast<std::uint64_t>(*clusters.begin(k)) + 1u;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return first(a) < first(b); });
  Clusters sorted;
  sorted.indices.reserve(clusters.indices.size());
  sorted.offsets.reserve(n + 1);
  for (const std::size_t k : order) {
    sorted.indices.insert(sorted.indices.end(), clusters.begin(k), clusters.end(k));
    sorted.offsets.push_back(static_cast<std::uint32_t>(sorted.indices.size()));
  }
  clusters = std::move(sorted);
}

std::uint32_t EuclideanClusterer::find(std::uint32_t k) {
  while (parent_[k] != k) {
    parent_[k] = parent_[parent_[k]];  // path halving
    k = parent_[k];
  }
  return k;
}

void EuclideanClusterer::unite(std::uint32_t a, std::uint32_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  if (size_[a] < size_[b]) std::swap(a, b);  // union by size
  parent_[b] = a;
  size_[a] += size_[b];
}

void EuclideanClusterer::cluster(const std::vector<Eigen::Vector3f>& points, const std::uint32_t* subset,
                                 std::size_t count, const EuclideanClusteringParams& params, Clusters& out) {
  if (count == 0) return;
  const float threshold_sq = neighbour_threshold_sq(params.tolerance_m);
  // Any pair with squared_distance < threshold_sq differs by less than tolerance·(1 + 1e-6) per
  // axis; the 1e-3 margin keeps such pairs within one column and one z window despite rounding in
  // the column index.
  const float window_m = params.tolerance_m * 1.001f;

  float min_x = points[subset[0]].x(), max_x = min_x;
  float min_y = points[subset[0]].y(), max_y = min_y;
  for (std::size_t k = 1; k < count; ++k) {
    const Eigen::Vector3f& p = points[subset[k]];
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  // Columns of at least window_m; coarser when the extent would need too many (still exact: a
  // bigger cell only adds candidate pairs).
  constexpr float kMaxColumnsPerAxis = 2048.0f;
  const float extent_m = std::max(max_x - min_x, max_y - min_y);
  const float cell_m = std::max(window_m, extent_m / kMaxColumnsPerAxis);
  const float inv_cell = 1.0f / cell_m;
  const auto nx = static_cast<std::uint32_t>((max_x - min_x) * inv_cell) + 1;
  const auto ny = static_cast<std::uint32_t>((max_y - min_y) * inv_cell) + 1;
  const std::size_t columns = static_cast<std::size_t>(nx) * ny;

  // Counting sort of the points by column (column = ix·ny + iy).
  column_of_.resize(count);
  column_start_.assign(columns + 1, 0);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3f& p = points[subset[k]];
    const auto ix = std::min(nx - 1, static_cast<std::uint32_t>((p.x() - min_x) * inv_cell));
    const auto iy = std::min(ny - 1, static_cast<std::uint32_t>((p.y() - min_y) * inv_cell));
    column_of_[k] = ix * ny + iy;
    ++column_start_[column_of_[k] + 1];
  }
  std::partial_sum(column_start_.begin(), column_start_.end(), column_start_.begin());
  fill_.assign(column_start_.begin(), column_start_.end() - 1);
  entries_.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3f& p = points[subset[k]];
    entries_[fill_[column_of_[k]]++] = Entry{p.x(), p.y(), p.z(), static_cast<std::uint32_t>(k)};
  }
  for (std::size_t c = 0; c < columns; ++c) {
    if (column_start_[c + 1] - column_start_[c] > 1) {
      std::sort(entries_.begin() + column_start_[c], entries_.begin() + column_start_[c + 1],
                [](const Entry& a, const Entry& b) { return a.z < b.z; });
    }
  }

  parent_.resize(count);
  std::iota(parent_.begin(), parent_.end(), std::uint32_t{0});
  size_.assign(count, 1);

  const auto close = [threshold_sq](const Entry& a, const Entry& b) {
    return squared_distance(Eigen::Vector3f(a.x, a.y, a.z), Eigen::Vector3f(b.x, b.y, b.z)) < threshold_sq;
  };
  // Column a against a different column b, both sorted by z: a sliding z window over b.
  const auto sweep = [&](std::uint32_t ca, std::uint32_t cb) {
    std::uint32_t lo = column_start_[cb];
    const std::uint32_t end_b = column_start_[cb + 1];
    if (lo == end_b) return;
    for (std::uint32_t i = column_start_[ca]; i < column_start_[ca + 1]; ++i) {
      const Entry& a = entries_[i];
      while (lo < end_b && entries_[lo].z < a.z - window_m) ++lo;
      for (std::uint32_t j = lo; j < end_b && entries_[j].z <= a.z + window_m; ++j) {
        if (close(a, entries_[j])) unite(a.k, entries_[j].k);
      }
    }
  };
  for (std::uint32_t ix = 0; ix < nx; ++ix) {
    for (std::uint32_t iy = 0; iy < ny; ++iy) {
      const std::uint32_t c = ix * ny + iy;
      const std::uint32_t begin = column_start_[c];
      const std::uint32_t end = column_start_[c + 1];
      if (begin == end) continue;
      for (std::uint32_t i = begin; i < end; ++i) {
        for (std::uint32_t j = i + 1; j < end && entries_[j].z <= entries_[i].z + window_m; ++j) {
          if (close(entries_[i], entries_[j])) unite(entries_[i].k, entries_[j].k);
        }
      }
      // Forward half of the 8-neighbourhood; the other half sees this column as its forward one.
      if (iy + 1 < ny) sweep(c, c + 1);
      if (ix + 1 < nx) {
        if (iy > 0) sweep(c, c + ny - 1);
        sweep(c, c + ny);
        if (iy + 1 < ny) sweep(c, c + ny + 1);
      }
    }
  }

  // Emit the components in the order of their first subset position, points in subset order.
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  label_.assign(count, kNone);
  fill_.clear();  // reused: output position per new cluster
  std::size_t next = out.indices.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t r = find(static_cast<std::uint32_t>(k));
    if (label_[r] != kNone || size_[r] < params.min_points || size_[r] > params.max_points) continue;
    label_[r] = static_cast<std::uint32_t>(fill_.size());
    fill_.push_back(static_cast<std::uint32_t>(next));
    next += size_[r];
    out.offsets.push_back(static_cast<std::uint32_t>(next));
  }
  out.indices.resize(next);
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t label = label_[find(static_cast<std::uint32_t>(k))];
    if (label != kNone) out.indices[fill_[label]++] = subset[k];
  }
}

}  // namespace motl
