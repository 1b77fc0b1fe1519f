#pragma once
// The 3D detection stage of Yan et al. (IROS 2018 §III-A): one revolution in, the clusters that
// are candidate people (and the rest, which are negative samples) out, each with its 61-D
// features. Classification is not here: the 3D detection thread classifies the human-sized
// clusters with the current SVM.
//
// Two segmentations (README "3D detection"):
//   kAdaptive   the paper's: height filter -> adaptive clustering. Bit for bit the paper's
//               clusters (with merge_ring_splits off), for a faithful reproduction.
//   kSeparated  the same ring clustering, coarser (separated_tolerance_step_m) and with ring
//               splits merged; points on static structure (StaticMap, when the robot's pose is
//               known) are clustered apart from the others, and every cluster is then split at
//               its people's heads (PersonSplitter); each cluster that reaches down to the
//               height filter's cut takes back the returns of the low band under it (its feet).

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "motl/core/adaptive_clustering.hpp"
#include "motl/core/cluster_features.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/height_filter.hpp"
#include "motl/core/lidar_point.hpp"
#include "motl/core/odometry.hpp"
#include "motl/core/person_split.hpp"
#include "motl/core/static_map.hpp"
#include "motl/core/volume_filter.hpp"

namespace motl {

enum class Segmentation : std::uint8_t { kAdaptive, kSeparated };
const char* to_string(Segmentation segmentation);

struct Detection3dOptions {
  HeightFilterOptions height;
  AdaptiveClusteringOptions clustering;
  VolumeFilterOptions volume;
  Segmentation segmentation = Segmentation::kSeparated;
  // kSeparated only: the clustering's tolerance step and ring merge (replacing those of
  // `clustering`), the head split, and the static map (only with a pose).
  float separated_tolerance_step_m = 0.15f;
  // kSeparated only: the volume filter's min_thin_side_m and thin_max_across_m (replacing those
  // of `volume`), for clusters with a head (PersonSplitter) off the static structure; the others
  // get the paper's filter.
  float separated_min_thin_side_m = 0.1f;
  float separated_thin_max_across_m = 0.6f;
  bool separated_merge_ring_splits = true;
  PersonSplitOptions split;
  bool static_map = true;
  StaticMapOptions map;
  // kSeparated only: a cluster whose lowest point is within low_reach_m of height.z_min_m takes
  // the points of the height filter's low band (height.low_band_m) under its robot-frame
  // footprint grown by low_margin_m, each point going to the first such cluster. The ground-truth
  // box of a person holds their feet; without them a person's box loses its lowest 0.2 m and,
  // with the stride, part of its length. 0 margin and reach still take the points right under.
  float low_margin_m = 0.1f;
  float low_reach_m = 0.5f;
};

// The robot in the odometry frame at the first and last firing of a revolution; a point's pose
// is interpolated at its own stamp (the robot turns up to ~0.1 rad during one revolution, which
// moves a wall 10 m away by a metre).
struct RevolutionPose {
  TimeNs start_ns = 0, end_ns = 0;
  Pose2d start, end;
  Pose2d at(TimeNs stamp_ns) const;
};

struct Cluster3d {
  std::vector<std::uint32_t> point_indices;  // into Revolution::points, ascending
  Box3 box;                                  // robot frame, axis-aligned
  Eigen::Vector3f centroid_m = Eigen::Vector3f::Zero();  // robot frame, mean of the points
  FeatureVector features{};                  // cluster_features.hpp layout
  bool human_sized = false;                  // passed the volume filter
  // kSeparated with a pose: its points lie on static structure (StaticMap). Static points and
  // the others are clustered apart, so a cluster is either one or the other.
  bool on_static_structure = false;
  // How far above the box's top the lowest return over its footprint (0.25 m cells) lies, of
  // those just above the height filter (HeightFilterOptions::above_band_m); +inf when none.
  // A wall or pillar goes on up: its next beam hits right above the cluster. Over a person
  // there is nothing, or a ceiling several beams higher.
  float above_gap_m = std::numeric_limits<float>::infinity();
};

// Owned by one thread (the 3D detection thread): holds scratch buffers reused per revolution.
class Detector3d {
 public:
  explicit Detector3d(Detection3dOptions options = {});

  // Clusters of `revolution` in canonical order (ascending smallest point index). The reference
  // stays valid until the next call. `pose` is the robot in the odometry frame during the
  // revolution; without it (nullptr) the static map is neither used nor updated (it would need
  // a robot that never moves).
  const std::vector<Cluster3d>& detect(const Revolution& revolution, const RevolutionPose* pose = nullptr);

  // The intermediate results of the last detect(), for benchmarks and diagnostics.
  const FilteredCloud& filtered() const { return filtered_; }
  const Clusters& clusters() const { return clusters_; }  // indices into filtered()
  // Per filtered() point: on static structure (kSeparated with a pose), else all 0.
  const std::vector<std::uint8_t>& static_points() const { return is_static_; }
  std::size_t static_point_count() const { return static_count_; }
  const StaticMap& static_map() const { return map_; }
  // A new data timeline (TimelineRestart, as Tracker::restart_timeline): the static map starts afresh.
  void restart_timeline() { map_.clear(); }
  const Detection3dOptions& options() const { return options_; }

 private:
  // Appends the cluster of filtered() points `members` (ascending) to out_. A human-sized
  // cluster with a head (PersonSplitter) protects its cells in the static map.
  void emit(const std::uint32_t* members, std::size_t count, bool has_head);
  void cluster_separated(const Revolution& revolution, const RevolutionPose* pose);
  // The 0.25 m cells of the robot frame (±above_half_cells_ around the sensor): the cell of a
  // point (false outside), and the cells under an xy rectangle (clipped; empty when outside).
  struct CellRange {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    std::size_t side = 0;
    std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * side + static_cast<std::size_t>(x); }
  };
  bool cell_of(const Eigen::Vector3f& p, std::uint32_t& cell) const;
  CellRange cells_under(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi) const;
  // The lowest point above z_max in each 0.25 m cell of the robot frame, then per box.
  void grid_points_above();
  float lowest_above(const Box3& box) const;
  // The height filter's low band in the same 0.25 m cells (a list per cell), none taken.
  void grid_points_below();
  // Appends to the gathered points and `indices` (then sorted) the untaken low-band points under
  // `box` grown by low_margin_m, and marks them taken.
  void take_points_below(const Box3& box, std::vector<std::uint32_t>& indices);

  Detection3dOptions options_;
  AdaptiveClusterer clusterer_;
  PersonSplitter splitter_;
  StaticMap map_;
  std::vector<std::uint8_t> is_static_;
  std::size_t static_count_ = 0;
  std::vector<Eigen::Vector3f> subset_m_;
  std::vector<std::uint32_t> subset_index_;
  Clusters subset_clusters_;
  Clusters unordered_;
  std::vector<std::uint32_t> part_;
  std::vector<std::uint32_t> members_;
  std::vector<std::uint8_t> protect_;
  std::vector<Eigen::Vector2d> odom_xy_m_;  // per filtered point
  std::vector<float> z_m_;
  std::vector<std::uint32_t> order_;
  std::vector<Cluster3d> sorted_;
  FilteredCloud filtered_;
  Clusters clusters_;
  std::vector<Eigen::Vector3f> gathered_robot_m_;
  std::vector<float> gathered_range_m_;
  std::vector<std::uint8_t> gathered_intensity_;
  std::vector<Cluster3d> out_;
  std::size_t used_ = 0;  // of out_, while detect() fills it
  int above_half_cells_ = 0;                 // the grid spans ±above_half_cells_ cells
  std::vector<float> above_lowest_;          // (2 half + 1)^2, +inf outside above_touched_
  std::vector<std::uint32_t> above_touched_;
  std::vector<std::uint32_t> below_first_;   // per cell, the first low point (or kNone)
  std::vector<std::uint32_t> below_next_;    // per low point, the next in its cell
  std::vector<std::uint32_t> below_touched_;
  std::vector<std::uint8_t> below_taken_;
};

// The height filter Detector3d runs with `options`: the paper's clustering (kAdaptive) keeps no
// low band, so its clusters stay bit for bit the paper's. What a tool that filters the same
// revolution itself (the evaluation's surviving box) must use.
HeightFilterOptions effective_height_filter(const Detection3dOptions& options);
// The volume filter it runs with: the paper's clustering has no thin side.
VolumeFilterOptions effective_volume_filter(const Detection3dOptions& options);

// Convenience for tests and tools: a fresh Detector3d per call.
std::vector<Cluster3d> detect_clusters(const Revolution& revolution, const Detection3dOptions& options);

}  // namespace motl
