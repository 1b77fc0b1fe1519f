#include "depth_frames.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "motl/sim/recording.hpp"
#include "recorded_depth.hpp"
#include "motl/sim/world.hpp"
#include "motl/sim/xtion_renderer.hpp"

namespace motl::tools {

namespace {

class RenderedDepthSource final : public LabelledDepthSource {
 public:
  RenderedDepthSource(const std::string& scene_path, std::uint64_t seed, double seconds, std::uint32_t every)
      : scene_(enable_xtion(sim::load_scene_file(scene_path))),
        world_(scene_, seed, seconds + 60.0),
        renderer_(world_, scene_.xtion, sim::default_start_utc_ns(), seed),
        end_ns_(renderer_.start_utc_ns() + static_cast<TimeNs>(seconds * 1e9)),
        every_(every == 0 ? 1 : every) {}

  bool next(LabelledDepthFrame& out) override {
    // Frames between the ones taken are rendered too: the renderer's noise streams advance per
    // frame, so a frame's pixels do not depend on `every`.
    for (std::uint32_t i = 0; i < every_; ++i) {
      if (renderer_.next_stamp_ns() >= end_ns_) return false;
      renderer_.render(rendered_);
    }
    out.image = rendered_.image;
    out.people = sim::upper_body_truth(world_, renderer_, rendered_);
    return true;
  }
  const sim::XtionSpec& spec() const override { return scene_.xtion; }

 private:
  static sim::Scene enable_xtion(sim::Scene scene) {
    scene.xtion.enabled = true;
    return scene;
  }

  sim::Scene scene_;
  sim::World world_;
  sim::XtionRenderer renderer_;
  TimeNs end_ns_;
  std::uint32_t every_;
  sim::RenderedDepthFrame rendered_;
};

sim::Activity activity_of(const std::string& state) {
  if (state == "walking") return sim::Activity::kWalking;
  if (state == "sitting") return sim::Activity::kSitting;
  return sim::Activity::kStanding;
}

class RecordedDepthSource final : public LabelledDepthSource {
 public:
  RecordedDepthSource(const std::string& dir, std::uint32_t every)
      : spec_(sim::load_scene_file((std::filesystem::path(dir) / "scene.yaml").string()).xtion),
        depth_(dir),
        truth_path_((std::filesystem::path(dir) / "truth.jsonl").string()),
        truth_(truth_path_, std::ios::binary),
        every_(every == 0 ? 1 : every) {
    if (!truth_) throw std::runtime_error(truth_path_ + ": cannot open");
  }

  bool next(LabelledDepthFrame& out) override {
    for (std::uint32_t i = 0; i < every_; ++i) {
      if (!depth_.next(out.image)) return false;
      if (!next_truth(out.people)) throw std::runtime_error(truth_path_ + ": no truth line for Xtion frame " +
                                                            std::to_string(frame_));
      ++frame_;
    }
    return true;
  }
  const sim::XtionSpec& spec() const override { return spec_; }

 private:
  // The next "xtion_frame" line, which must be frame_'s.
  bool next_truth(std::vector<sim::UpperBodyTruth>& people) {
    static constexpr const char* kPrefix = "{\"xtion_frame\":";
    std::string line;
    while (std::getline(truth_, line)) {
      if (line.rfind(kPrefix, 0) != 0) continue;
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || j.value("xtion_frame", std::uint64_t{0}) != frame_)
        throw std::runtime_error(truth_path_ + ": malformed or out-of-order Xtion truth line for frame " +
                                 std::to_string(frame_));
      people.clear();
      for (const nlohmann::json& p : j.at("people")) {
        sim::UpperBodyTruth t;
        t.person = p.at("person").get<std::uint32_t>();
        t.activity = activity_of(p.at("state").get<std::string>());
        const auto& h = p.at("head_top_robot");
        t.head_top_robot = sim::Vec3(h.at(0).get<double>(), h.at(1).get<double>(), h.at(2).get<double>());
        t.distance_m = p.at("distance_m").get<double>();
        t.depth_m = p.at("depth_m").get<double>();
        t.detectable = p.at("detectable").get<bool>();
        people.push_back(t);
      }
      return true;
    }
    return false;
  }

  sim::XtionSpec spec_;
  RecordedDepth depth_;
  std::string truth_path_;
  std::ifstream truth_;
  std::uint32_t every_;
  std::uint64_t frame_ = 0;
};

}  // namespace

std::unique_ptr<LabelledDepthSource> open_xtion_recording(const std::string& dir, std::uint32_t every) {
  if (!RecordedDepth::exists(dir)) throw std::runtime_error(dir + ": no xtion.oni and xtion_frames.csv (record with motl sim --xtion)");
  return std::make_unique<RecordedDepthSource>(dir, every);
}

std::unique_ptr<LabelledDepthSource> render_xtion_scene(const std::string& scene_path, std::uint64_t seed,
                                                        double seconds, std::uint32_t every) {
  return std::make_unique<RenderedDepthSource>(scene_path, seed, seconds, every);
}

CameraMount camera_mount(const sim::XtionSpec& spec) {
  const sim::MountPose& m = spec.mount;
  return CameraMount{m.x_m, m.y_m, m.z_m, m.roll_rad, m.pitch_rad, m.yaw_rad};
}

}  // namespace motl::tools
