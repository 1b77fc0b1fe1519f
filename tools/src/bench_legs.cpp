// `motl bench legs`: the 2D leg detector per UTM-30LX scan (1081 steps) on simulated scans of the
// scene, with the shipped model (config/legs/utm30lx.model): median, p99 and max of the whole
// LegDetector::detect (points, segmentation, 14 features per segment, the forest, pairing) and of
// the forest alone, and the segments per scan.
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

#include "bench.hpp"
#include "bench_util.hpp"
#include "leg_scans.hpp"
#include "motl/core/leg_detector.hpp"
#include "motl/daemon/leg_model_file.hpp"

namespace motl::tools {

int bench_legs(const BenchOptions& options) {
  std::vector<LaserScan> scans;
  std::shared_ptr<const LegForest> forest;
  try {
    forest = daemon::load_leg_model("");
    auto source = render_hokuyo_scene(options.scene, options.seed, options.seconds);
    LabelledScan s;
    while (source->next(s)) scans.push_back(std::move(s.scan));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench legs: %s\n", e.what());
    return 1;
  }
  if (scans.empty()) {
    std::fprintf(stderr, "motl bench legs: no scan in %.1f s\n", options.seconds);
    return 1;
  }
  LegDetector detector(forest, LaserMount{});
  std::vector<double> detect_ms, forest_ms, segments, people;
  std::vector<double> p;
  for (int rep = 0; rep < options.repetitions; ++rep) {
    for (const LaserScan& scan : scans) {
      auto start = BenchClock::now();
      const DetectionFrame frame = detector.detect(scan);
      detect_ms.push_back(ms_since(start));
      p.resize(detector.features().size());
      start = BenchClock::now();
      forest->probabilities(detector.features().data(), detector.features().size(), p.data());
      forest_ms.push_back(ms_since(start));
      if (rep == 0) {
        segments.push_back(static_cast<double>(detector.segments().size()));
        people.push_back(static_cast<double>(frame.detections.size()));
      }
    }
  }
  std::printf("motl bench legs: %s, seed %llu, %.1f s: %zu scans of %zu steps x %d repetitions, forest of %u trees\n",
              options.scene.c_str(), static_cast<unsigned long long>(options.seed), options.seconds, scans.size(),
              scans.front().range_m.size(), options.repetitions, forest->tree_count());
  std::printf("segments per scan: median %.0f, max %.0f; people per scan: median %.0f, max %.0f\n",
              percentile(segments, 0.5), percentile(segments, 1.0), percentile(people, 0.5), percentile(people, 1.0));
  std::printf("LegDetector::detect per scan: median %.4f ms, p99 %.4f ms, max %.4f ms\n", percentile(detect_ms, 0.5),
              percentile(detect_ms, 0.99), percentile(detect_ms, 1.0));
  std::printf("  of which the forest:        median %.4f ms, p99 %.4f ms, max %.4f ms\n", percentile(forest_ms, 0.5),
              percentile(forest_ms, 0.99), percentile(forest_ms, 1.0));
  return 0;
}

}  // namespace motl::tools
