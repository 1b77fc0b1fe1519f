#pragma once
// Euclidean clustering with a fixed tolerance: the connected components of the graph whose edges
// join points closer than the tolerance. The components are unique, so two implementations can
// be compared exactly: the fast grid clusterer here and the PCL reference
// (`pcl::EuclideanClusterExtraction`, euclidean_clustering_pcl.cpp), which is the test oracle and
// benchmark baseline.
//
// Neighbour predicate, shared by both (it is PCL's, read from PCL 1.13 / FLANN 1.9 sources):
// EuclideanClusterExtraction casts the tolerance to float, KdTreeFLANN::radiusSearch asks FLANN
// for float(r·r) (r promoted to double), FLANN's L2_Simple sums (Δx² + Δy²) + Δz² in float and
// RadiusResultSet keeps a point only when dist < radius. So points exactly at the tolerance are NOT
// neighbours. `neighbour_threshold_sq` and `squared_distance` reproduce this bit for bit.
//
// Size filtering follows PCL: a component with fewer than min or more than max points is dropped
// whole (never split).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace motl {

// Clusters as point indices, stored flat (no allocation per cluster). Canonical order, which
// every producer here guarantees: indices ascending within a cluster, clusters ordered by their
// smallest index.
struct Clusters {
  std::vector<std::uint32_t> indices;     // cluster k is indices[offsets[k], offsets[k+1])
  std::vector<std::uint32_t> offsets{0};  // size() + 1 entries

  std::size_t size() const { return offsets.size() - 1; }
  bool empty() const { return size() == 0; }
  const std::uint32_t* begin(std::size_t k) const { return indices.data() + offsets[k]; }
  const std::uint32_t* end(std::size_t k) const { return indices.data() + offsets[k + 1]; }
  std::size_t points(std::size_t k) const { return offsets[k + 1] - offsets[k]; }
  void clear() {
    indices.clear();
    offsets.assign(1, 0);
  }
  friend bool operator==(const Clusters& a, const Clusters& b) {
    return a.indices == b.indices && a.offsets == b.offsets;
  }
  friend bool operator!=(const Clusters& a, const Clusters& b) { return !(a == b); }
};

// Puts `clusters` into canonical order (see Clusters). Allocates; for tests and the reference.
void canonicalize(Clusters& clusters);

// float(r·r) with r = float(tolerance), as PCL computes the radius it hands FLANN.
inline float neighbour_threshold_sq(float tolerance_m) {
  const double r = static_cast<double>(tolerance_m);
  return static_cast<float>(r * r);
}

// FLANN's L2_Simple in float, same operation order.
inline float squared_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float dx = a.x() - b.x();
  const float dy = a.y() - b.y();
  const float dz = a.z() - b.z();
  float d2 = dx * dx;
  d2 += dy * dy;
  d2 += dz * dz;
  return d2;
}

struct EuclideanClusteringParams {
  float tolerance_m = 0.1f;          // neighbours: squared_distance < neighbour_threshold_sq
  std::uint32_t min_points = 5;      // components outside [min_points, max_points] are dropped
  std::uint32_t max_points = 30000;
};

// The fast clusterer: a uniform grid of cubic cells of side tolerance/√3 (less a margin), so all
// points of one cell are neighbours and start as one union-find component without a test; points
// are counting-sorted into x-y columns and sorted by z inside each, so a cell is a run of entries.
// Each cell is then compared with the cells at most 2 cells away (forward half only), skipping
// pairs already in one component and stopping at the first neighbour pair found. Dense surfaces
// thus cost about one test per cell pair instead of one per point pair. No PCL, no allocation once
// the scratch buffers have grown.
//
// Thread-compatible: owns scratch buffers; use one instance per thread.
class EuclideanClusterer {
 public:
  // Clusters points[subset[0..count)] and appends the clusters to `out`, as values of `subset`
  // (so a subset in ascending order yields canonical clusters). Non-finite coordinates are not
  // allowed (filter them first). `subset` entries must be distinct.
  void cluster(const std::vector<Eigen::Vector3f>& points, const std::uint32_t* subset, std::size_t count,
               const EuclideanClusteringParams& params, Clusters& out);

 private:
  struct Entry {
    float x, y, z;
    std::uint32_t k;  // position in the subset
  };
  struct Cell {
    std::uint32_t begin, end;  // range of entries_ (one column, one z cell)
    std::int32_t iz;
  };
  std::uint32_t find(std::uint32_t k);
  // Joins the components of two cells if any of their points are neighbours.
  bool connect(const Cell& a, const Cell& b, float threshold_sq);
  std::uint32_t link(std::uint32_t root_a, std::uint32_t root_b);  // returns the new root

  std::vector<Entry> entries_;
  std::vector<std::uint32_t> column_of_;
  std::vector<std::uint32_t> column_start_;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> cell_start_;  // cells of column c: cells_[cell_start_[c], cell_start_[c+1])
  std::vector<std::uint32_t> sorted_pos_;  // per subset position
  std::vector<std::uint32_t> parent_;      // union-find over sorted positions
  std::vector<std::uint32_t> size_;
  std::vector<std::uint32_t> label_;
  std::vector<std::uint32_t> fill_;
};

// The reference: pcl::EuclideanClusterExtraction with a pcl::search::KdTree built over the subset's
// points only, exactly what the original object3d_detector does per ring, except that the tree
// does not sort its results. (With sorted results PCL skips the first neighbour assuming it is the
// query itself, which is wrong for coincident points: they can end in different clusters.)
// Appends canonical clusters to `out`, as values of `subset`. Allocates; slow.
void cluster_euclidean_pcl(const std::vector<Eigen::Vector3f>& points, const std::uint32_t* subset,
                           std::size_t count, const EuclideanClusteringParams& params, Clusters& out);

}  // namespace motl
