#pragma once
// Ground-truth scores for the RGB-D upper-body detector (`motl train-upper-body`, its held-out
// test, the tests and the benchmark), and the labelled examples its template is built from.
//
// People: the truth of a frame (sim::UpperBodyTruth) lists everyone the camera sees. A person is
// "detectable" as the simulator defines it (head and shoulders mostly in view, within the
// camera's range). Detections (robot frame) are matched one-to-one to the people present, nearest
// first, within gate_m of the head's ground position. Precision = matched detections /
// detections; recall = detectable people matched / detectable people (a detection of someone
// barely visible is right, but missing them is not counted).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "depth_frames.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "motl/core/upper_body_template.hpp"

namespace motl::tools {

struct UpperBodyScoring {
  double gate_m = 0.4;
};

// Counts of one group of frames (all, or one range band or posture).
struct UpperBodyCounts {
  std::uint64_t detections = 0;
  std::uint64_t matched = 0;     // detections matched to a person present
  std::uint64_t detectable = 0;
  std::uint64_t found = 0;       // detectable people matched by a detection
  double precision() const;      // 0 without detections
  double recall() const;         // 0 without detectable people
};

inline constexpr std::array<double, 4> kUpperBodyRangeBands_m = {1.5, 2.5, 3.5, 1e9};

struct UpperBodyScore {
  UpperBodyCounts all;
  // Recall (detectable, found) by the person's distance from the camera (< 1.5, 1.5–2.5,
  // 2.5–3.5, > 3.5 m) and by posture (standing, walking, sitting).
  std::array<UpperBodyCounts, kUpperBodyRangeBands_m.size()> by_range{};
  std::array<UpperBodyCounts, 3> by_posture{};  // standing, walking, sitting
};

void score_upper_bodies(const DetectionFrame& frame, const std::vector<sim::UpperBodyTruth>& people,
                        const UpperBodyScoring& scoring, UpperBodyScore& score);

// The template examples of one frame: every ROI the detector's ROI step accepts that holds
// exactly one detectable person (their head's ground position inside the ROI's box, widened by
// gate_m) and no other person present.
void collect_template_examples(const LabelledDepthFrame& frame, UpperBodyRoiFinder& finder,
                               std::vector<UpperBodyRoi>& rois, const UpperBodyScoring& scoring,
                               std::vector<TemplateExample>& out);

// A table of the score (Markdown), for the command's output and the README.
std::string upper_body_score_table(const UpperBodyScore& score);

}  // namespace motl::tools
