#include "motl/core/detector3d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace motl {

const char* to_string(Segmentation segmentation) {
  return segmentation == Segmentation::kAdaptive ? "adaptive" : "separated";
}

Pose2d RevolutionPose::at(TimeNs stamp_ns) const {
  if (end_ns <= start_ns) return end;
  const double f = std::clamp(static_cast<double>(stamp_ns - start_ns) / static_cast<double>(end_ns - start_ns), 0.0, 1.0);
  return {start.x_m + f * (end.x_m - start.x_m), start.y_m + f * (end.y_m - start.y_m),
          start.yaw_rad + f * wrap_angle(end.yaw_rad - start.yaw_rad)};
}

namespace {

// The clustering of the separated segmentation: coarser, and ring splits merged, because the
// head split takes apart what the coarser tolerance joins.
AdaptiveClusteringOptions clustering_for(const Detection3dOptions& o) {
  AdaptiveClusteringOptions c = o.clustering;
  if (o.segmentation == Segmentation::kSeparated) {
    c.tolerance_step_m = o.separated_tolerance_step_m;
    c.merge_ring_splits = o.separated_merge_ring_splits;
  }
  return c;
}

}  // namespace

constexpr float kAboveCellM = 0.25f;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

Detector3d::Detector3d(Detection3dOptions options)
    : options_(std::move(options)),
      clusterer_(clustering_for(options_)),
      splitter_(options_.split),
      map_(options_.map) {
  options_.height = effective_height_filter(options_);
  options_.volume = effective_volume_filter(options_);
  const float reach = std::clamp(options_.height.max_range_m, 1.0f, 200.0f);
  above_half_cells_ = static_cast<int>(std::ceil(reach / kAboveCellM)) + 1;
  const auto side = static_cast<std::size_t>(2 * above_half_cells_ + 1);
  if (options_.height.above_band_m > 0.0f) above_lowest_.assign(side * side, std::numeric_limits<float>::infinity());
  if (options_.height.low_band_m > 0.0f) below_first_.assign(side * side, kNone);
}

bool Detector3d::cell_of(const Eigen::Vector3f& p, std::uint32_t& cell) const {
  const int h = above_half_cells_;
  const int cx = static_cast<int>(std::floor(p.x() / kAboveCellM)) + h;
  const int cy = static_cast<int>(std::floor(p.y() / kAboveCellM)) + h;
  if (cx < 0 || cy < 0 || cx > 2 * h || cy > 2 * h) return false;
  cell = static_cast<std::uint32_t>(cy) * static_cast<std::uint32_t>(2 * h + 1) + static_cast<std::uint32_t>(cx);
  return true;
}

Detector3d::CellRange Detector3d::cells_under(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi) const {
  const int h = above_half_cells_;
  CellRange r;
  r.side = static_cast<std::size_t>(2 * h + 1);
  r.x0 = std::max(0, static_cast<int>(std::floor(lo.x() / kAboveCellM)) + h);
  r.y0 = std::max(0, static_cast<int>(std::floor(lo.y() / kAboveCellM)) + h);
  r.x1 = std::min(2 * h, static_cast<int>(std::floor(hi.x() / kAboveCellM)) + h);
  r.y1 = std::min(2 * h, static_cast<int>(std::floor(hi.y() / kAboveCellM)) + h);
  return r;
}

void Detector3d::grid_points_below() {
  for (const std::uint32_t c : below_touched_) below_first_[c] = kNone;
  below_touched_.clear();
  const std::size_t n = filtered_.low_robot_m.size();
  below_next_.resize(n);
  below_taken_.assign(n, 0);
  if (below_first_.empty()) return;
  std::uint32_t c = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!cell_of(filtered_.low_robot_m[k], c)) {
      below_taken_[k] = 1;  // outside the grid: never given to a cluster
      continue;
    }
    if (below_first_[c] == kNone) below_touched_.push_back(c);
    below_next_[k] = below_first_[c];
    below_first_[c] = static_cast<std::uint32_t>(k);
  }
}

void Detector3d::take_points_below(const Box3& box, std::vector<std::uint32_t>& indices) {
  if (below_touched_.empty()) return;
  const float margin = options_.low_margin_m;
  const Eigen::Vector2f lo = box.min_m.head<2>() - Eigen::Vector2f::Constant(margin);
  const Eigen::Vector2f hi = box.max_m.head<2>() + Eigen::Vector2f::Constant(margin);
  const CellRange r = cells_under(lo, hi);
  for (int y = r.y0; y <= r.y1; ++y) {
    for (int x = r.x0; x <= r.x1; ++x) {
      for (std::uint32_t k = below_first_[r.index(x, y)]; k != kNone; k = below_next_[k]) {
        const Eigen::Vector3f& p = filtered_.low_robot_m[k];
        if (below_taken_[k] != 0 || p.x() < lo.x() || p.x() > hi.x() || p.y() < lo.y() || p.y() > hi.y()) continue;
        below_taken_[k] = 1;
        indices.push_back(filtered_.low_index[k]);
        gathered_robot_m_.push_back(p);
        gathered_range_m_.push_back(filtered_.low_range_m[k]);
        gathered_intensity_.push_back(filtered_.low_intensity[k]);
      }
    }
  }
}

void Detector3d::grid_points_above() {
  for (const std::uint32_t c : above_touched_) above_lowest_[c] = std::numeric_limits<float>::infinity();
  above_touched_.clear();
  if (above_lowest_.empty()) return;
  std::uint32_t c = 0;
  for (const Eigen::Vector3f& p : filtered_.above_m) {
    if (!cell_of(p, c)) continue;
    if (std::isinf(above_lowest_[c])) above_touched_.push_back(c);
    above_lowest_[c] = std::min(above_lowest_[c], p.z());
  }
}

float Detector3d::lowest_above(const Box3& box) const {
  float lowest = std::numeric_limits<float>::infinity();
  if (above_touched_.empty()) return lowest;
  const CellRange r = cells_under(box.min_m.head<2>(), box.max_m.head<2>());
  for (int y = r.y0; y <= r.y1; ++y) {
    for (int x = r.x0; x <= r.x1; ++x) lowest = std::min(lowest, above_lowest_[r.index(x, y)]);
  }
  return lowest;
}

void Detector3d::emit(const std::uint32_t* members, std::size_t count, bool has_head) {
  if (used_ == out_.size()) out_.emplace_back();
  Cluster3d& cluster = out_[used_++];
  cluster.point_indices.clear();
  gathered_robot_m_.clear();
  gathered_range_m_.clear();
  gathered_intensity_.clear();
  for (std::size_t j = 0; j < count; ++j) {
    const std::uint32_t i = members[j];
    cluster.point_indices.push_back(filtered_.index[i]);
    gathered_robot_m_.push_back(filtered_.robot_m[i]);
    gathered_range_m_.push_back(filtered_.range_m[i]);
    gathered_intensity_.push_back(filtered_.intensity[i]);
  }
  cluster.box = bounding_box(gathered_robot_m_.data(), gathered_robot_m_.size());
  // Its feet back from the height filter's low band (kSeparated).
  if (!below_touched_.empty() && cluster.box.min_m.z() <= options_.height.z_min_m + options_.low_reach_m) {
    const std::size_t own = cluster.point_indices.size();
    take_points_below(cluster.box, cluster.point_indices);
    if (cluster.point_indices.size() > own) {
      const auto middle = cluster.point_indices.begin() + static_cast<std::ptrdiff_t>(own);
      std::sort(middle, cluster.point_indices.end());
      std::inplace_merge(cluster.point_indices.begin(), middle, cluster.point_indices.end());
      cluster.box = bounding_box(gathered_robot_m_.data(), gathered_robot_m_.size());
    }
  }
  const std::size_t n = gathered_robot_m_.size();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : gathered_robot_m_) sum += p.cast<double>();
  cluster.centroid_m = (sum / static_cast<double>(n)).cast<float>();
  cluster.on_static_structure = static_count_ > 0 && count > 0 && is_static_[members[0]] != 0;
  // The human volume filter; its thin side only for a cluster with a head and off the static
  // structure (a piece of wall is as thin).
  if (has_head && !cluster.on_static_structure) {
    cluster.human_sized = is_human_sized(cluster.box, options_.volume);
  } else {
    VolumeFilterOptions strict = options_.volume;
    strict.min_thin_side_m = 0.0f;
    cluster.human_sized = is_human_sized(cluster.box, strict);
  }
  cluster.above_gap_m = cluster.human_sized ? lowest_above(cluster.box) - cluster.box.max_m.z()
                                            : std::numeric_limits<float>::infinity();
  // The 61-D features (Yan et al. 2017, Table I).
  cluster.features =
      compute_features(ClusterPoints{gathered_robot_m_.data(), gathered_range_m_.data(), gathered_intensity_.data(), n});
  // A person-like cluster of points off the static structure protects its cells in the map.
  if (has_head && !protect_.empty() && cluster.human_sized) {
    for (std::size_t j = 0; j < count; ++j) {
      if (is_static_[members[j]] == 0) protect_[members[j]] = 1;
    }
  }
}

const std::vector<Cluster3d>& Detector3d::detect(const Revolution& revolution, const RevolutionPose* pose) {
  // Ground, ceiling and self removal (robot frame).
  filter_height(revolution, options_.height, filtered_);
  grid_points_above();
  grid_points_below();
  used_ = 0;
  if (options_.segmentation == Segmentation::kAdaptive) {
    // Adaptive clustering: 14 nested rings, tolerance growing with range.
    clusterer_.cluster(filtered_.sensor_m, clusters_);
    for (std::size_t k = 0; k < clusters_.size(); ++k) emit(clusters_.begin(k), clusters_.points(k), false);
    out_.resize(used_);
    return out_;
  }
  cluster_separated(revolution, pose);
  return out_;
}

void Detector3d::cluster_separated(const Revolution& revolution, const RevolutionPose* pose) {
  const std::size_t n = filtered_.size();
  const bool mapped = options_.static_map && pose != nullptr;
  static_count_ = 0;
  if (mapped) {
    // Each point into the odometry frame at its own firing time (8 poses per revolution).
    constexpr std::size_t kSteps = 8;
    Pose2d step[kSteps + 1];
    double cos_yaw[kSteps + 1], sin_yaw[kSteps + 1];
    const TimeNs span_ns = std::max<TimeNs>(1, pose->end_ns - pose->start_ns);
    for (std::size_t j = 0; j <= kSteps; ++j) {
      step[j] = pose->at(pose->start_ns + span_ns * static_cast<TimeNs>(j) / static_cast<TimeNs>(kSteps));
      cos_yaw[j] = std::cos(step[j].yaw_rad);
      sin_yaw[j] = std::sin(step[j].yaw_rad);
    }
    odom_xy_m_.resize(n);
    z_m_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const TimeNs t = revolution.points[filtered_.index[i]].stamp_ns - pose->start_ns;
      const auto j = static_cast<std::size_t>(
          std::clamp<TimeNs>((t * static_cast<TimeNs>(kSteps) + span_ns / 2) / span_ns, 0, kSteps));
      const Eigen::Vector3f& p = filtered_.robot_m[i];
      odom_xy_m_[i] = {step[j].x_m + cos_yaw[j] * p.x() - sin_yaw[j] * p.y(),
                       step[j].y_m + sin_yaw[j] * p.x() + cos_yaw[j] * p.y()};
      z_m_[i] = p.z();
    }
    static_count_ = map_.classify(odom_xy_m_.data(), z_m_.data(), n, is_static_);
  } else {
    is_static_.assign(n, 0);
  }
  // Static structure and the rest are clustered apart, each with the adaptive clustering.
  if (static_count_ == 0) {
    clusterer_.cluster(filtered_.sensor_m, clusters_);
  } else {
    unordered_.clear();
    for (std::uint8_t pass = 0; pass < 2; ++pass) {
      subset_m_.clear();
      subset_index_.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (is_static_[i] != pass) continue;
        subset_m_.push_back(filtered_.sensor_m[i]);
        subset_index_.push_back(static_cast<std::uint32_t>(i));
      }
      clusterer_.cluster(subset_m_, subset_clusters_);
      for (std::size_t k = 0; k < subset_clusters_.size(); ++k) {
        for (const std::uint32_t* i = subset_clusters_.begin(k); i != subset_clusters_.end(k); ++i)
          unordered_.indices.push_back(subset_index_[*i]);
        unordered_.offsets.push_back(static_cast<std::uint32_t>(unordered_.indices.size()));
      }
    }
    order_.resize(unordered_.size());
    std::iota(order_.begin(), order_.end(), std::uint32_t{0});
    std::sort(order_.begin(), order_.end(),
              [this](std::uint32_t a, std::uint32_t b) { return *unordered_.begin(a) < *unordered_.begin(b); });
    clusters_.clear();
    for (const std::uint32_t k : order_) {
      clusters_.indices.insert(clusters_.indices.end(), unordered_.begin(k), unordered_.end(k));
      clusters_.offsets.push_back(static_cast<std::uint32_t>(clusters_.indices.size()));
    }
  }
  if (mapped) {
    protect_.assign(n, 0);
  } else {
    protect_.clear();
  }

  // People apart: each cluster split at its heads (PersonSplitter).
  bool split_any = false;
  for (std::size_t k = 0; k < clusters_.size(); ++k) {
    const std::size_t count = clusters_.points(k);
    subset_m_.clear();
    for (const std::uint32_t* i = clusters_.begin(k); i != clusters_.end(k); ++i)
      subset_m_.push_back(filtered_.robot_m[*i]);
    const std::size_t parts = splitter_.split(subset_m_.data(), count, options_.volume, part_);
    if (parts == 1) {
      emit(clusters_.begin(k), count, !splitter_.heads().empty());
      continue;
    }
    split_any = true;
    for (std::uint32_t p = 0; p < parts; ++p) {
      members_.clear();
      for (std::size_t j = 0; j < count; ++j) {
        if (part_[j] == p) members_.push_back(clusters_.begin(k)[j]);
      }
      const bool remainder = p + 1 == parts;
      if (members_.empty() || (remainder && members_.size() < options_.clustering.min_cluster_points)) continue;
      emit(members_.data(), members_.size(), !remainder);
    }
  }
  out_.resize(used_);
  if (split_any) {
    std::sort(out_.begin(), out_.end(),
              [](const Cluster3d& a, const Cluster3d& b) { return a.point_indices.front() < b.point_indices.front(); });
  }
  if (mapped) {
    const double duration_s = static_cast<double>(revolution.end_ns - revolution.start_ns) / 1e9;
    map_.update(odom_xy_m_.data(), z_m_.data(), protect_.data(), n, {pose->end.x_m, pose->end.y_m},
                revolution.end_ns, static_cast<float>(std::clamp(duration_s, 0.0, 0.2)));
  }
}

HeightFilterOptions effective_height_filter(const Detection3dOptions& options) {
  HeightFilterOptions h = options.height;
  if (options.segmentation == Segmentation::kAdaptive) h.low_band_m = 0.0f;  // no feet given back
  return h;
}

VolumeFilterOptions effective_volume_filter(const Detection3dOptions& options) {
  VolumeFilterOptions v = options.volume;
  v.min_thin_side_m = options.segmentation == Segmentation::kSeparated ? options.separated_min_thin_side_m : 0.0f;
  v.thin_max_across_m = options.separated_thin_max_across_m;
  return v;
}

std::vector<Cluster3d> detect_clusters(const Revolution& revolution, const Detection3dOptions& options) {
  Detector3d detector(options);
  return detector.detect(revolution);
}

}  // namespace motl
