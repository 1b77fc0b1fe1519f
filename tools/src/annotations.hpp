#pragma once
// Annotated frames for evaluating a learned classifier on real data (tools/sim/FORMATS.md
// "annotations.jsonl"): one file per test set, one JSON line per annotated VLP-16 revolution: its
// stamp (the revolution's end, as `motl annotate export` writes it) and per person an
// axis-aligned 3D box in the sensor frame or the robot's base_link, with a category (pedestrian;
// group and dont_care are neither positives nor negatives; candidate is an export's unreviewed
// box, which evaluation refuses) and a visibility.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "motl/core/detection.hpp"
#include "motl/core/time.hpp"

namespace motl::tools {

enum class AnnotationCategory { kPedestrian, kGroup, kDontCare, kCandidate };
const char* to_string(AnnotationCategory c);

struct AnnotatedBox {
  AnnotationCategory category = AnnotationCategory::kPedestrian;
  Box3 box;              // in the frame's `frame`
  bool partial = false;  // visibility: partially visible (scored like visible)
};

struct AnnotatedFrame {
  TimeNs stamp_ns = 0;
  bool base_link = false;  // boxes in the robot's base_link; else the VLP-16's sensor frame
  std::vector<AnnotatedBox> boxes;
  std::uint64_t line = 0;  // in the file, for errors
};

struct Annotations {
  std::string path;
  std::vector<AnnotatedFrame> frames;  // in stamp order
};

// Throws std::runtime_error naming the file, the line and what is wrong (not JSON, a missing or
// unknown key, a box whose min is not below its max, an unknown category, stamps out of order).
Annotations read_annotations(const std::string& path);
// One frame as its JSON line (with a trailing newline).
std::string annotation_line(const AnnotatedFrame& frame);

// Labels as the L-CAS annotation tool (cloud_annotation_tool) writes them beside the PCD frames of
// `motl annotate export`: DIR/STAMP.txt, one line a box, "category cx cy cz minx miny minz maxx
// maxy maxz visibility" (sensor frame; category pedestrian or group, anything else a dont_care;
// visibility 0 visible, 1 partially). An empty file is a frame without people; a PCD frame
// without its .txt is not annotated. Throws std::runtime_error naming the file and line.
Annotations read_lcas_labels(const std::string& dir, std::size_t* frames_without_labels = nullptr);

// A box of `frame` in the sensor frame: base_link boxes through the mount's inverse (the axis-
// aligned box of the turned corners).
Box3 sensor_box(const AnnotatedFrame& frame, const AnnotatedBox& box, const Eigen::Isometry3f& sensor_to_robot);

// The annotated frame for a revolution that ends at `end_ns`: the one whose stamp is within
// `tolerance_ns` of it (nullptr when none).
const AnnotatedFrame* find_frame(const Annotations& a, TimeNs end_ns, TimeNs tolerance_ns);

}  // namespace motl::tools
