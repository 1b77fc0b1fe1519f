// The PCL reference clusterer: the only translation unit that includes PCL segmentation headers.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include "motl/core/euclidean_clustering.hpp"

namespace motl {

void cluster_euclidean_pcl(const std::vector<Eigen::Vector3f>& points, const std::uint32_t* subset,
                           std::size_t count, const EuclideanClusteringParams& params, Clusters& out) {
  if (count == 0) return;
  // A cloud of the subset's points only, as the original builds one KdTree per ring.
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3f& p = points[subset[k]];
    (*cloud)[k] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>(/*sorted=*/false);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(static_cast<double>(params.tolerance_m));
  extraction.setMinClusterSize(static_cast<int>(params.min_points));
  extraction.setMaxClusterSize(static_cast<int>(params.max_points));
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);

  Clusters local;
  for (const pcl::PointIndices& c : found) {
    for (const auto i : c.indices) local.indices.push_back(subset[static_cast<std::size_t>(i)]);
    local.offsets.push_back(static_cast<std::uint32_t>(local.indices.size()));
  }
  canonicalize(local);
  const auto base = static_cast<std::uint32_t>(out.indices.size());
  out.indices.insert(out.indices.end(), local.indices.begin(), local.indices.end());
  for (std::size_t k = 1; k < local.offsets.size(); ++k) out.offsets.push_back(base + local.offsets[k]);
}

}  // namespace motl
