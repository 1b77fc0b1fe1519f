#pragma once
// Xtion depth frames with their upper-body ground truth, for building the upper-body detector's
// template and scoring the detector (`motl train-upper-body`, tests, benchmarks): rendered in
// memory from a scene with the scene's own camera mount and noise.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/depth_image.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/xtion_truth.hpp"

namespace motl::tools {

struct LabelledDepthFrame {
  DepthImage image;                          // sim clock
  std::vector<sim::UpperBodyTruth> people;   // robot frame at the exposure
};

// Owned by one thread.
class LabelledDepthSource {
 public:
  virtual ~LabelledDepthSource() = default;
  // The next frame with its truth; false at the end.
  virtual bool next(LabelledDepthFrame& out) = 0;
  virtual const sim::XtionSpec& spec() const = 0;
};

// The depth frames of a recording made with the Xtion (DIR/xtion.oni, xtion_frames.csv, the
// "xtion_frame" lines of truth.jsonl and scene.yaml for the camera), every `every`-th frame, as
// OpenNI2's player gives them. Throws std::runtime_error naming the file when one is missing or
// its truth does not match the frames.
std::unique_ptr<LabelledDepthSource> open_xtion_recording(const std::string& dir, std::uint32_t every = 1);

// Renders `seconds` of a scene's Xtion in memory, every `every`-th frame (1 = all 30 a second),
// with the Xtion on whether or not the scene enables it. Throws sim::SceneError on a bad scene.
std::unique_ptr<LabelledDepthSource> render_xtion_scene(const std::string& scene_path, std::uint64_t seed,
                                                        double seconds, std::uint32_t every = 1);

// The camera mount of a scene's Xtion as the upper-body detector takes it.
CameraMount camera_mount(const sim::XtionSpec& spec);

}  // namespace motl::tools
