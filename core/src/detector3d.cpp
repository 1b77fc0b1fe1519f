#include "motl/core/detector3d.hpp"

namespace motl {

Detector3d::Detector3d(Detection3dOptions options)
    : options_(std::move(options)), clusterer_(options_.clustering) {}

const std::vector<Cluster3d>& Detector3d::detect(const Revolution& revolution) {
  // Ground, ceiling and self removal (robot frame).
  filter_height(revolution, options_.height, filtered_);
  // Adaptive clustering: 14 nested rings, tolerance growing with range.
  clusterer_.cluster(filtered_.sensor_m, clusters_);

  out_.resize(clusters_.size());
  for (std::size_t k = 0; k < clusters_.size(); ++k) {
    Cluster3d& cluster = out_[k];
    cluster.point_indices.clear();
    gathered_robot_m_.clear();
    gathered_range_m_.clear();
    gathered_intensity_.clear();
    for (const std::uint32_t* i = clusters_.begin(k); i != clusters_.end(k); ++i) {
      cluster.point_indices.push_back(filtered_.index[*i]);
      gathered_robot_m_.push_back(filtered_.robot_m[*i]);
      gathered_range_m_.push_back(filtered_.range_m[*i]);
      gathered_intensity_.push_back(filtered_.intensity[*i]);
    }
    const std::size_t n = gathered_robot_m_.size();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : gathered_robot_m_) sum += p.cast<double>();
    cluster.centroid_m = (sum / static_cast<double>(n)).cast<float>();
    // Box and the human volume filter.
    cluster.box = bounding_box(gathered_robot_m_.data(), n);
    cluster.human_sized = is_human_sized(cluster.box, options_.volume);
    // The 61-D features (Yan et al. 2017, Table I).
    cluster.features =
        compute_features(ClusterPoints{gathered_robot_m_.data(), gathered_range_m_.data(), gathered_intensity_.data(), n});
  }
  return out_;
}

std::vector<Cluster3d> detect_clusters(const Revolution& revolution, const Detection3dOptions& options) {
  Detector3d detector(options);
  return detector.detect(revolution);
}

}  // namespace motl
