#pragma once
// Upper-body ground truth of the simulated Xtion (tools/sim/FORMATS.md): for one rendered depth
// frame, every person the camera sees or looks at, with where the head is, how much of the head
// and shoulders the frame shows, and whether an upper-body detector should find the person.
//
// Head and shoulders: the part of a person within kHeadShouldersDrop · H below the head top (H the
// body height): head (0.13 H), neck gap (0.05 H) and the top 0.05 H of the trunk and arms below
// the shoulder line (body_model.cpp's proportions), whatever the posture (sitting lowers the
// trunk as a whole). Measured in the world's z from each pixel's depth.
//
// detectable: the head top projects into the image, the head centre's depth lies within
// [min_range_m, max_range_m], and the frame shows at least kDetectableFraction of the head and
// shoulders pixels the person would give unoccluded and uncropped (and at least
// kMinHeadShouldersPixels). The unoccluded count is an estimate: the person's own primitives
// are cast alone on a grid over their projected head-and-shoulders box (every pixel up to
// kMaxExpectedSamples rays, coarser beyond and scaled), outside the image too, so being cut by
// the image border counts like occlusion.
//
// truth.jsonl line, one per frame (readers of revolutions and Hokuyo scans skip it by its first
// key):
//   {"xtion_frame":N,"stamp_ns":..,"device_timestamp_us":..,
//    "camera":{"position":[x,y,z],"yaw_pitch_roll_rad":[y,p,r]},
//    "people":[{"person":43,"state":"standing","distance_m":2.118,"depth_m":2.117,
//               "head_top_robot":[x,y,z],"head_top_optical":[x,y,z],"head_uv":[u,v] (or null),
//               "pixels":9120,"head_pixels":1530,"head_shoulders_pixels":5011,
//               "head_shoulders_expected":5230,"detectable":true}, ...]}
//
// Functions are pure; the writer is owned by one thread.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "motl/sim/world.hpp"
#include "motl/sim/xtion_renderer.hpp"

namespace motl::sim {

inline constexpr double kHeadShouldersDrop = 0.23;       // of the body height, below the head top
inline constexpr double kDetectableFraction = 0.6;
inline constexpr std::uint32_t kMinHeadShouldersPixels = 100;
inline constexpr std::uint32_t kMaxExpectedSamples = 4096;

struct UpperBodyTruth {
  std::uint32_t person = kNoObject;
  Activity activity = Activity::kStanding;
  Vec3 head_top_robot = Vec3::Zero();    // base_link at the frame's exposure (x forward, y left, z up)
  Vec3 head_top_optical = Vec3::Zero();  // camera optical frame (x right, y down, z forward)
  bool head_in_image = false;            // the head centre projects into the image
  double head_u = 0.0;                   // the head centre's pixel, when head_in_image
  double head_v = 0.0;
  bool head_top_in_image = false;
  double distance_m = 0.0;               // camera centre to head centre
  double depth_m = 0.0;                  // the head centre's optical z
  std::uint32_t pixels = 0;              // pixels with a depth on this person
  std::uint32_t head_pixels = 0;         // of them on the head (Part::kHead)
  std::uint32_t head_shoulders_pixels = 0;
  std::uint32_t head_shoulders_expected = 0;  // unoccluded and uncropped, estimated
  bool detectable = false;
};

// Every person present at the frame's exposure who has pixels in it or whose head centre lies in
// front of the camera within the image, in person order.
std::vector<UpperBodyTruth> upper_body_truth(const World& world, const XtionRenderer& renderer,
                                             const RenderedDepthFrame& frame);

// The frame's truth.jsonl line, with the trailing newline.
std::string xtion_truth_line(const RenderedDepthFrame& frame, const std::vector<UpperBodyTruth>& people);

// Writes one truth.jsonl line per frame.
class XtionTruthWriter {
 public:
  XtionTruthWriter(const World& world, const XtionRenderer& renderer, std::ostream& out);
  void add(const RenderedDepthFrame& frame);

 private:
  const World& world_;
  const XtionRenderer& renderer_;
  std::ostream& out_;
};

}  // namespace motl::sim
