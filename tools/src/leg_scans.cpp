#include "leg_scans.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include "recorded_scans.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/world.hpp"

namespace motl::tools {
namespace {

class RecordingSource final : public LabelledScanSource {
 public:
  explicit RecordingSource(const std::string& dir) : scans_(dir), truth_(dir) {}

  bool next(LabelledScan& out) override {
    LaserScan scan;
    while (scans_.next(scan)) {
      // The truth record of this scan: the one whose first step is within half a period.
      const TimeNs tolerance = sim::Utm30lxRenderer::kScanPeriodNs / 2;
      while (!truth_done_ && (!have_truth_ || first_step_ns(truth_scan_) < scan.first_step_ns - tolerance)) {
        have_truth_ = truth_.next(truth_scan_);
        if (!have_truth_) {
          truth_done_ = true;
          if (!truth_.error().empty()) throw std::runtime_error(truth_.error());
        }
      }
      if (!have_truth_ || std::llabs(first_step_ns(truth_scan_) - scan.first_step_ns) > tolerance ||
          truth_scan_.steps.size() != scan.range_m.size()) {
        ++unmatched_;
        continue;
      }
      out.scan = std::move(scan);
      out.hits = std::move(truth_scan_.steps);
      out.legs = std::move(truth_scan_.legs);
      have_truth_ = false;
      return true;
    }
    return false;
  }

  std::uint64_t unmatched() const override { return unmatched_; }

 private:
  static TimeNs first_step_ns(const sim::HokuyoScanTruth& t) {
    return t.stamp_ns + sim::Utm30lxRenderer::kFirstStepDelayNs;
  }

  RecordedScans scans_;
  sim::HokuyoTruthReader truth_;
  sim::HokuyoScanTruth truth_scan_;
  bool have_truth_ = false;
  bool truth_done_ = false;
  std::uint64_t unmatched_ = 0;
};

class RenderedSource final : public LabelledScanSource {
 public:
  RenderedSource(const std::string& scene_path, std::uint64_t seed, double seconds)
      : scene_(sim::load_scene_file(scene_path)),
        world_(scene_, seed, seconds + 60.0),
        renderer_(world_, scene_.hokuyo, sim::default_start_utc_ns(), seed),
        end_ns_(renderer_.start_utc_ns() + static_cast<TimeNs>(seconds * 1e9)) {}

  bool next(LabelledScan& out) override {
    if (renderer_.next_stamp_ns() >= end_ns_) return false;
    renderer_.render(rendered_);
    out.scan = sim::to_laser_scan(rendered_);
    out.hits = rendered_.hits;
    out.legs = sim::leg_truth(world_, renderer_, rendered_);
    return true;
  }

 private:
  sim::Scene scene_;
  sim::World world_;
  sim::Utm30lxRenderer renderer_;
  TimeNs end_ns_;
  sim::RenderedScan rendered_;
};

}  // namespace

std::unique_ptr<LabelledScanSource> open_hokuyo_recording(const std::string& dir) {
  return std::make_unique<RecordingSource>(dir);
}

std::unique_ptr<LabelledScanSource> render_hokuyo_scene(const std::string& scene_path, std::uint64_t seed,
                                                        double seconds) {
  return std::make_unique<RenderedSource>(scene_path, seed, seconds);
}

}  // namespace motl::tools
