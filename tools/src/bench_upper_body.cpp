// `motl bench upper-body`: the RGB-D upper-body detector per 640x480 Xtion frame on simulated
// frames of the scene, with the shipped template (config/upper_body/xtion.template): median, p99
// and max of the whole UpperBodyDetector::detect (point cloud, occupancy map, ROIs, template
// search, NMS) and of the ROI step alone, and ROIs and people per frame. One thread (one core).
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

#include "bench.hpp"
#include "bench_util.hpp"
#include "depth_frames.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "motl/daemon/leg_model_file.hpp"

namespace motl::tools {

int bench_upper_body(const BenchOptions& options) {
  std::vector<DepthImage> frames;
  std::shared_ptr<const UpperBodyTemplate> tmpl;
  CameraMount mount;
  try {
    tmpl = daemon::load_upper_body_template("");
    auto source = render_xtion_scene(options.scene, options.seed, options.seconds, 3);
    mount = camera_mount(source->spec());
    LabelledDepthFrame f;
    while (source->next(f)) frames.push_back(std::move(f.image));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench upper-body: %s\n", e.what());
    return 1;
  }
  if (frames.empty()) {
    std::fprintf(stderr, "motl bench upper-body: no frame in %.1f s\n", options.seconds);
    return 1;
  }
  UpperBodyDetector detector(tmpl, mount);
  UpperBodyRoiFinder finder(mount);
  std::vector<UpperBodyRoi> rois;
  std::vector<double> detect_ms, roi_ms, accepted, people;
  for (int rep = 0; rep < options.repetitions; ++rep) {
    for (const DepthImage& image : frames) {
      auto start = BenchClock::now();
      const DetectionFrame frame = detector.detect(image);
      detect_ms.push_back(ms_since(start));
      start = BenchClock::now();
      finder.find(image, rois);
      roi_ms.push_back(ms_since(start));
      if (rep == 0) {
        double n = 0;
        for (const UpperBodyRoi& r : rois) n += r.status == UpperBodyRoiStatus::kAccepted ? 1 : 0;
        accepted.push_back(n);
        people.push_back(static_cast<double>(frame.detections.size()));
      }
    }
  }
  std::printf("motl bench upper-body: %s, seed %llu, %.1f s: %zu frames of %dx%d (every 3rd) x %d repetitions\n",
              options.scene.c_str(), static_cast<unsigned long long>(options.seed), options.seconds, frames.size(),
              frames.front().width, frames.front().height, options.repetitions);
  std::printf("accepted ROIs per frame: median %.0f, max %.0f; people per frame: median %.0f, max %.0f\n",
              percentile(accepted, 0.5), percentile(accepted, 1.0), percentile(people, 0.5), percentile(people, 1.0));
  std::printf("UpperBodyDetector::detect per frame: median %.3f ms, p99 %.3f ms, max %.3f ms (at 30 Hz: %.1f%% of a core)\n",
              percentile(detect_ms, 0.5), percentile(detect_ms, 0.99), percentile(detect_ms, 1.0),
              3.0 * percentile(detect_ms, 0.5));
  std::printf("  of which the ROI step:           median %.3f ms, p99 %.3f ms, max %.3f ms\n", percentile(roi_ms, 0.5),
              percentile(roi_ms, 0.99), percentile(roi_ms, 1.0));
  return 0;
}

}  // namespace motl::tools
