// `motl bench clustering`: the adaptive clustering of the 3D pipeline, the fast grid clusterer
// against the PCL reference (pcl::EuclideanClusterExtraction per ring, as the paper's code), on
// the same height-filtered revolutions in the same process. Prints per-revolution median and p99
// of each, their ratio, and whether every revolution's clusters are identical (exit 1 if not);
// also the whole Detector3d::detect (filter, segmentation, boxes, features; no classifier) with
// the paper's adaptive segmentation and with the separated one, and their ratio.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <vector>

#include <Eigen/Geometry>

#include "bench.hpp"
#include "bench_util.hpp"
#include "labelled_revolutions.hpp"
#include "scene_mount.hpp"
#include "motl/core/adaptive_clustering.hpp"
#include "motl/core/detector3d.hpp"
#include "motl/core/height_filter.hpp"
#include "motl/sim/scene.hpp"

namespace motl::tools {
namespace {

using Clock = BenchClock;

}  // namespace

int bench_clustering(const BenchOptions& options) {
  std::vector<Revolution> revolutions;
  HeightFilterOptions height;
  try {
    height.sensor_to_robot = scene_mount(options.scene);
    auto source = render_scene(options.scene, options.seed, options.seconds);
    LabelledRevolution labelled;
    while (source->next(labelled)) revolutions.push_back(std::move(labelled.revolution));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench clustering: %s\n", e.what());
    return 1;
  }
  if (revolutions.empty()) {
    std::fprintf(stderr, "motl bench clustering: no complete revolution in %.1f s\n", options.seconds);
    return 1;
  }

  FilteredCloud filtered;
  AdaptiveClusterer clusterer;
  Clusters grid, reference;
  std::vector<double> filter_ms, grid_ms, pcl_ms, ratio;
  std::vector<double> points, kept, clusters;
  std::size_t identical = 0;
  // The whole detection stage as the 3D thread runs it (filter, segmentation, boxes, features),
  // with each segmentation: the paper's and the separated one (static map fed a pose).
  Detection3dOptions detection;
  detection.height = height;
  detection.segmentation = Segmentation::kAdaptive;
  Detector3d detector(detection);
  detection.segmentation = Segmentation::kSeparated;
  Detector3d separated(detection);
  std::vector<double> detect_ms, separated_ms, separated_ratio;
  for (int rep = 0; rep < options.repetitions; ++rep) {
    for (const Revolution& rev : revolutions) {
      auto start = Clock::now();
      filter_height(rev, height, filtered);
      filter_ms.push_back(ms_since(start));
      start = Clock::now();
      clusterer.cluster(filtered.sensor_m, grid, ClusteringMethod::kGrid);
      grid_ms.push_back(ms_since(start));
      start = Clock::now();
      clusterer.cluster(filtered.sensor_m, reference, ClusteringMethod::kPclReference);
      pcl_ms.push_back(ms_since(start));
      start = Clock::now();
      detector.detect(rev);
      detect_ms.push_back(ms_since(start));
      // The rendered scene carries no odometry: the pose is held at the origin, which costs
      // what a real pose costs (every point placed, looked up and added to the map).
      RevolutionPose pose;
      pose.start_ns = rev.start_ns;
      pose.end_ns = rev.end_ns;
      start = Clock::now();
      separated.detect(rev, &pose);
      separated_ms.push_back(ms_since(start));
      separated_ratio.push_back(separated_ms.back() / std::max(detect_ms.back(), 1e-6));
      ratio.push_back(pcl_ms.back() / std::max(grid_ms.back(), 1e-6));
      if (rep == 0) {
        identical += grid == reference;
        points.push_back(static_cast<double>(rev.points.size()));
        kept.push_back(static_cast<double>(filtered.size()));
        clusters.push_back(static_cast<double>(grid.size()));
      }
    }
  }

  std::printf("motl bench clustering: %s, seed %llu, %.1f s: %zu revolutions x %d repetitions\n",
              options.scene.c_str(), static_cast<unsigned long long>(options.seed), options.seconds,
              revolutions.size(), options.repetitions);
  std::printf("per revolution (median): %.0f points, %.0f after the height filter, %.0f clusters\n",
              percentile(points, 0.5), percentile(kept, 0.5), percentile(clusters, 0.5));
  std::printf("%-34s %10s %10s\n", "stage (ms per revolution)", "median", "p99");
  std::printf("%-34s %10.3f %10.3f\n", "height filter", percentile(filter_ms, 0.5), percentile(filter_ms, 0.99));
  std::printf("%-34s %10.3f %10.3f\n", "adaptive clustering, grid", percentile(grid_ms, 0.5), percentile(grid_ms, 0.99));
  std::printf("%-34s %10.3f %10.3f\n", "adaptive clustering, PCL reference", percentile(pcl_ms, 0.5),
              percentile(pcl_ms, 0.99));
  std::printf("%-34s %10.3f %10.3f\n", "Detector3d::detect, adaptive", percentile(detect_ms, 0.5),
              percentile(detect_ms, 0.99));
  std::printf("%-34s %10.3f %10.3f\n", "Detector3d::detect, separated", percentile(separated_ms, 0.5),
              percentile(separated_ms, 0.99));
  std::printf("ratio separated / adaptive: %.2fx (ratio of medians), %.2fx (median of per-revolution ratios); "
              "budget: separated median <= 3 ms\n",
              percentile(separated_ms, 0.5) / std::max(percentile(detect_ms, 0.5), 1e-6),
              percentile(separated_ratio, 0.5));
  std::printf("ratio PCL / grid: %.1fx (ratio of medians), %.1fx (median of per-revolution ratios); goal >= 20x\n",
              percentile(pcl_ms, 0.5) / std::max(percentile(grid_ms, 0.5), 1e-6), percentile(ratio, 0.5));
  const bool all_identical = identical == revolutions.size();
  std::printf("identical clusters: %s (%zu of %zu revolutions)\n", all_identical ? "yes" : "NO", identical,
              revolutions.size());
  return all_identical ? 0 : 1;
}

}  // namespace motl::tools
