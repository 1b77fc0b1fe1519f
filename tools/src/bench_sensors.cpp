// `motl bench scip`: the Hokuyo receive path (hokuyo::Stream: SCIP framing, sums, decoding, clock
// mapping, LaserScan) over the simulated scene's ME scan replies, in 4 KiB reads as a USB tty
// delivers them: scans per second on one core, beside a plain MD stream.
//
// `motl bench tracker`: the tracker with both LiDARs at full rate, the 3D detections (10 Hz) and
// the leg detections (40 Hz) of the simulated scene, in stamp order as motld's merger releases
// them: time per frame, median and p99, per detector.

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "bench.hpp"
#include "bench_util.hpp"
#include "labelled_revolutions.hpp"
#include "leg_scans.hpp"
#include "motl/core/leg_detector.hpp"
#include "motl/daemon/leg_model_file.hpp"
#include "motl/daemon/perception_stages.hpp"
#include "motl/drivers/hokuyo_stream.hpp"
#include "motl/drivers/scip_encoder.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/utm30lx_renderer.hpp"
#include "motl/sim/world.hpp"
#include "scene_mount.hpp"

namespace motl::tools {

namespace {

// The scene's scans as one stream of scan replies (MD or ME), as the sensor would send them.
std::string scan_stream(const BenchOptions& options, scip::ScanType type, std::size_t& scans) {
  const sim::Scene scene = sim::load_scene_file(options.scene);
  const sim::World world(scene, options.seed, options.seconds + 60.0);
  sim::Utm30lxRenderer renderer(world, scene.hokuyo, 0, options.seed);
  scip::ScanRequest request;
  request.type = type;
  std::string bytes;
  sim::RenderedScan scan;
  scans = 0;
  const auto total = static_cast<std::size_t>(options.seconds * 40.0);
  for (std::size_t i = 0; i < total; ++i) {
    renderer.render(scan);
    for (std::uint32_t& d : scan.distance_mm) d = std::min<std::uint32_t>(d, 262143);
    if (!scip::append_scan_reply(request, "", scan.timestamp_ms, scan.distance_mm,
                                 type == scip::ScanType::kMe ? scan.intensity : std::vector<std::uint32_t>{}, bytes))
      throw std::runtime_error("a rendered scan does not encode");
    ++scans;
  }
  return bytes;
}

// Decodes `bytes` in 4 KiB reads; returns the seconds taken and checks every scan came out.
double decode_seconds(const std::string& bytes, std::size_t expected_scans) {
  hokuyo::Stream stream;
  std::vector<LaserScan> out;
  std::size_t scans = 0;
  const auto start = BenchClock::now();
  TimeNs host_ns = 1'700'000'000LL * kNsPerS;
  for (std::size_t at = 0; at < bytes.size(); at += 4096) {
    host_ns += 25 * kNsPerMs * 4096 / 7000;  // ~7 kB a scan every 25 ms
    stream.add(std::string_view(bytes).substr(at, 4096), host_ns, out);
    scans += out.size();
    out.clear();
  }
  const double s = ms_since(start) / 1e3;
  if (scans != expected_scans)
    std::fprintf(stderr, "motl bench scip: decoded %zu of %zu scans (%llu drops)\n", scans, expected_scans,
                 static_cast<unsigned long long>(stream.counters().drops()));
  return s;
}

}  // namespace

int bench_scip(const BenchOptions& options) {
  try {
    for (const scip::ScanType type : {scip::ScanType::kMe, scip::ScanType::kMd}) {
      std::size_t scans = 0;
      const std::string bytes = scan_stream(options, type, scans);
      std::vector<double> seconds;
      for (int rep = 0; rep < options.repetitions; ++rep) seconds.push_back(decode_seconds(bytes, scans));
      const double median = percentile(seconds, 0.5);
      std::printf("motl bench scip: %s, %zu scans of 1081 steps (%.1f MB): %.0f scans/s on one core (median of %d), "
                  "%.1f MB/s, %.3f ms a scan; the sensor sends 40 scans/s\n",
                  type == scip::ScanType::kMe ? "ME (distance + intensity)" : "MD (distance)", scans,
                  static_cast<double>(bytes.size()) / 1e6, static_cast<double>(scans) / median, options.repetitions,
                  static_cast<double>(bytes.size()) / 1e6 / median, median * 1e3 / static_cast<double>(scans));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench scip: %s\n", e.what());
    return 1;
  }
  return 0;
}

int bench_tracker(const BenchOptions& options) {
  std::vector<DetectionFrame> frames;
  try {
    // The 3D frames of the scene's revolutions and the leg frames of its scans.
    auto revolutions = render_scene(options.scene, options.seed, options.seconds);
    daemon::Detection3dStageOptions detection_options;
    detection_options.detection.height.sensor_to_robot = scene_mount(options.scene);
    daemon::Detection3dStage detection(detection_options);
    LabelledRevolution labelled;
    daemon::Detection3dOutput out;
    while (revolutions->next(labelled)) {
      detection.process(labelled.revolution, nullptr, out);
      frames.push_back(out.frame);
    }
    const sim::MountPose m = sim::load_scene_file(options.scene).hokuyo.mount;
    LegDetector legs(daemon::load_leg_model(""), LaserMount{m.x_m, m.y_m, m.z_m, m.yaw_rad});
    auto scans = render_hokuyo_scene(options.scene, options.seed, options.seconds);
    LabelledScan scan;
    while (scans->next(scan)) frames.push_back(legs.detect(scan.scan));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench tracker: %s\n", e.what());
    return 1;
  }
  std::stable_sort(frames.begin(), frames.end(),
                   [](const DetectionFrame& a, const DetectionFrame& b) { return a.stamp_ns < b.stamp_ns; });
  std::vector<double> lidar_ms, legs_ms;
  std::size_t live_max = 0, born = 0;
  for (int rep = 0; rep < options.repetitions; ++rep) {
    daemon::TrackingStageOptions o;
    o.labels.mode = LabelMode::k3dPlus2d;
    daemon::TrackingStage stage(o);
    daemon::TrackingOutput sink;
    // In stamp order, as the merger releases them (frames sorted above): each frame's predict,
    // associate, update, births, deletions and the labelling of the trajectories it ended.
    for (const DetectionFrame& f : frames) {
      const auto start = BenchClock::now();
      stage.process(f, sink);
      (f.detector == DetectorId::kLidar3d ? lidar_ms : legs_ms).push_back(ms_since(start));
      live_max = std::max(live_max, stage.tracker().tracks().size());
    }
    born = stage.tracker().counters().tracks_born;
  }
  std::printf("motl bench tracker: %s, seed %llu, %.1f s: %zu frames (3D and legs) x %d repetitions, up to %zu live "
              "tracks, %zu born\n",
              options.scene.c_str(), static_cast<unsigned long long>(options.seed), options.seconds, frames.size(),
              options.repetitions, live_max, born);
  std::printf("3D frame (10 Hz):  predict + associate + update + labels: median %.4f ms, p99 %.4f ms\n",
              percentile(lidar_ms, 0.5), percentile(lidar_ms, 0.99));
  std::printf("leg frame (40 Hz): predict + associate + update + labels: median %.4f ms, p99 %.4f ms\n",
              percentile(legs_ms, 0.5), percentile(legs_ms, 0.99));
  return 0;
}

}  // namespace motl::tools
