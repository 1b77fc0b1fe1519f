#include "depth_frames.hpp"

#include "motl/sim/recording.hpp"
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

}  // namespace

std::unique_ptr<LabelledDepthSource> render_xtion_scene(const std::string& scene_path, std::uint64_t seed,
                                                        double seconds, std::uint32_t every) {
  return std::make_unique<RenderedDepthSource>(scene_path, seed, seconds, every);
}

CameraMount camera_mount(const sim::XtionSpec& spec) {
  const sim::MountPose& m = spec.mount;
  return CameraMount{m.x_m, m.y_m, m.z_m, m.roll_rad, m.pitch_rad, m.yaw_rad};
}

}  // namespace motl::tools
