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

std::uint32_t EuclideanClusterer::link(std::uint32_t root_a, std::uint32_t root_b) {
  if (size_[root_a] < size_[root_b]) std::swap(root_a, root_b);  // union by size
  parent_[root_b] = root_a;
  size_[root_a] += size_[root_b];
  return root_a;
}

bool EuclideanClusterer::connect(const Cell& a, const Cell& b, float threshold_sq) {
  const std::uint32_t root_a = find(a.begin);
  const std::uint32_t root_b = find(b.begin);
  if (root_a == root_b) return false;
  for (std::uint32_t i = a.begin; i < a.end; ++i) {
    const Eigen::Vector3f p(entries_[i].x, entries_[i].y, entries_[i].z);
    for (std::uint32_t j = b.begin; j < b.end; ++j) {
      if (squared_distance(p, Eigen::Vector3f(entries_[j].x, entries_[j].y, entries_[j].z)) < threshold_sq) {
        link(root_a, root_b);
        return true;
      }
    }
  }
  return false;
}

void EuclideanClusterer::cluster(const std::vector<Eigen::Vector3f>& points, const std::uint32_t* subset,
                                 std::size_t count, const EuclideanClusteringParams& params, Clusters& out) {
  if (count == 0) return;
  const float threshold_sq = neighbour_threshold_sq(params.tolerance_m);

  Eigen::Vector3f lo = points[subset[0]], hi = lo;
  for (std::size_t k = 1; k < count; ++k) {
    lo = lo.cwiseMin(points[subset[k]]);
    hi = hi.cwiseMax(points[subset[k]]);
  }
  // Cells of side tolerance/√3 less 1 %: any two points of one cell are closer than the tolerance
  // (the margin dwarfs float rounding for coordinates of tens of metres), so a cell is joined
  // without a test; neighbours (|Δ| < tolerance < 2 cells per axis) are at most 2 cells apart.
  // A coarser cell (huge extents only) is still exact: cells are then checked pair by pair.
  constexpr float kMaxCellsPerAxis = 2048.0f;
  const float extent_m = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const float fine_m = params.tolerance_m * 0.99f / std::sqrt(3.0f);
  const bool cells_are_cliques = extent_m / fine_m < kMaxCellsPerAxis;
  const float cell_m = cells_are_cliques ? fine_m : extent_m / kMaxCellsPerAxis;
  const float inv_cell = 1.0f / cell_m;
  const auto nx = static_cast<std::uint32_t>((hi.x() - lo.x()) * inv_cell) + 1;
  const auto ny = static_cast<std::uint32_t>((hi.y() - lo.y()) * inv_cell) + 1;
  const std::size_t columns = static_cast<std::size_t>(nx) * ny;

  // Counting sort of the points by column (column = ix·ny + iy), then each column by z.
  column_of_.resize(count);
  column_start_.assign(columns + 1, 0);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3f& p = points[subset[k]];
    const auto ix = std::min(nx - 1, static_cast<std::uint32_t>((p.x() - lo.x()) * inv_cell));
    const auto iy = std::min(ny - 1, static_cast<std::uint32_t>((p.y() - lo.y()) * inv_cell));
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

  // Cells: runs of equal z cell index inside each column (CSR over columns).
  cells_.clear();
  cell_start_.resize(columns + 1);
  for (std::size_t c = 0; c < columns; ++c) {
    cell_start_[c] = static_cast<std::uint32_t>(cells_.size());
    for (std::uint32_t i = column_start_[c]; i < column_start_[c + 1]; ++i) {
      const auto iz = static_cast<std::int32_t>((entries_[i].z - lo.z()) * inv_cell);
      if (cells_.empty() || i == column_start_[c] || cells_.back().iz != iz) {
        cells_.push_back(Cell{i, i + 1, iz});
      } else {
        cells_.back().end = i + 1;
      }
    }
  }
  cell_start_[columns] = static_cast<std::uint32_t>(cells_.size());

  // Union-find over sorted positions; each cell starts as one component when it is a clique.
  parent_.resize(count);
  size_.resize(count);
  for (const Cell& cell : cells_) {
    for (std::uint32_t i = cell.begin; i < cell.end; ++i) {
      parent_[i] = cells_are_cliques ? cell.begin : i;
      size_[i] = 1;
    }
    if (cells_are_cliques) {
      size_[cell.begin] = cell.end - cell.begin;
    } else {
      for (std::uint32_t i = cell.begin; i < cell.end; ++i) {
        for (std::uint32_t j = i + 1; j < cell.end; ++j) connect(Cell{i, i + 1, 0}, Cell{j, j + 1, 0}, threshold_sq);
      }
    }
  }

  // Cells of column ca against cells of column cb within 2 z cells (same column: only higher ones).
  const auto sweep = [&](std::uint32_t ca, std::uint32_t cb) {
    std::uint32_t first = cell_start_[cb];
    const std::uint32_t end_b = cell_start_[cb + 1];
    for (std::uint32_t a = cell_start_[ca]; a < cell_start_[ca + 1] && first < end_b; ++a) {
      const std::int32_t iz = cells_[a].iz;
      while (first < end_b && cells_[first].iz < iz - 2) ++first;
      for (std::uint32_t b = first; b < end_b && cells_[b].iz <= iz + 2; ++b) {
        if (ca != cb || cells_[b].iz > iz) connect(cells_[a], cells_[b], threshold_sq);
      }
    }
  };
  for (std::uint32_t ix = 0; ix < nx; ++ix) {
    for (std::uint32_t iy = 0; iy < ny; ++iy) {
      const std::uint32_t c = ix * ny + iy;
      if (cell_start_[c] == cell_start_[c + 1]) continue;
      // Forward half of the 5×5 column neighbourhood; the rest see this column as forward.
      sweep(c, c);
      for (std::uint32_t dy = 1; dy <= 2 && iy + dy < ny; ++dy) sweep(c, c + dy);
      for (std::uint32_t dx = 1; dx <= 2 && ix + dx < nx; ++dx) {
        for (std::int32_t dy = -2; dy <= 2; ++dy) {
          const std::int64_t jy = static_cast<std::int64_t>(iy) + dy;
          if (jy < 0 || jy >= static_cast<std::int64_t>(ny)) continue;
          sweep(c, (ix + dx) * ny + static_cast<std::uint32_t>(jy));
        }
      }
    }
  }
  sorted_pos_.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) sorted_pos_[entries_[i].k] = i;

  // Emit the components in the order of their first subset position, points in subset order.
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  label_.assign(count, kNone);
  fill_.clear();  // reused: output position per new cluster
  std::size_t next = out.indices.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t r = find(sorted_pos_[k]);
    if (label_[r] != kNone || size_[r] < params.min_points || size_[r] > params.max_points) continue;
    label_[r] = static_cast<std::uint32_t>(fill_.size());
    fill_.push_back(static_cast<std::uint32_t>(next));
    next += size_[r];
    out.offsets.push_back(static_cast<std::uint32_t>(next));
  }
  out.indices.resize(next);
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t label = label_[find(sorted_pos_[k])];
    if (label != kNone) out.indices[fill_[label]++] = subset[k];
  }
}

}  // namespace motl
