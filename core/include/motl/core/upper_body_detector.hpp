#pragma once
// The RGB-D upper-body detector (Jafari et al., "Real-time RGB-D based people detection and
// tracking for mobile robots and head-worn cameras", ICRA 2014; the STRANDS upper_body_detector
// the paper's authors released), one of the paper's static detectors: one depth image in, one
// DetectionFrame of people out.
//
//   1. ground plane: fixed, from the CameraMount (CameraGround, upper_body_rois.hpp)
//   2. ROIs: occupancy histogram on the ground, connected components, height and range tests,
//      image box (UpperBodyRoiFinder, upper_body_rois.hpp)
//   3. per accepted ROI and scale: crop, depth band, resample to template scale, head
//      candidates on the top contour (upper_body_template.hpp); around each candidate the
//      template slides over x ∈ cx ± evaluation_x_steps·stride, y ∈ cy + {0..y_steps}·stride;
//      score = Σ (T − C/median)² / size² over the window (mean squared difference, lower is
//      better), best position kept; candidates scoring < evaluation_nms_threshold_lm enter a
//      greedy non-maximum suppression over the whole frame, best score first: a candidate is
//      suppressed when the overlap of the two templates' silhouettes, placed on their image
//      boxes (intersection over union), is >= greedy_nms_overlap_threshold; survivors scoring <
//      greedy_nms_threshold are people
//   4. position: the 3D point at the window's image centre at the median depth, moved into
//      the robot frame by the mount. Probability: (1 − score / t) · min(1, (r₀ / r)²), t the
//      smaller of the two score thresholds, r the ground distance from the camera and r₀ =
//      confidence_full_range_m (4 m): the template distance is nominally independent of range,
//      but structured-light depth noise grows with the square of the range (Khoshelham &
//      Elberink 2012) and the paper uses this detector only at close range; the factor is
//      the ratio of the depth noise at r₀ to that at r.
//
// Simplified from the reference, each for a reason:
// - The head candidates come from the top contour of the crop itself; the reference first
//   applies a morphological opening (a 3×3 cross erosion then dilation), which only removes
//   one-pixel specks: a speck adds a candidate, which is scored like any other and rejected.
// - The reference evaluates each connected component of the cropped binary image separately
//   (zeroing the others); here the whole crop is one image. Other components only matter where
//   they fall inside the 30×30 window, and there they are part of what the camera sees.
// - The score divides by size² (the window area); the reference divides by the area of the
//   window's columns inside the crop plus one and reads past the crop's right edge.
// - Crops are resampled by nearest neighbour, and the box is not clipped vertically (the
//   reference moves a box cut by the image top down, which changes its scale).
// - Non-maximum suppression runs once over the frame, not once per ROI: the same person seen in
//   two ROIs (a bag beside them merging, a scale) gives one detection.
// - The template size is the template's (30 by default: the reference's 150×150 file down-sampled
//   at start to template_size 30 is a 30×30 UpperBodyTemplate here).
//
// Owned by one thread (the RGB-D detection thread): holds scratch buffers reused per frame; once
// they have grown, a frame allocates nothing but the returned DetectionFrame's vector. The
// template is shared, immutable.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "motl/core/depth_image.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/upper_body_rois.hpp"
#include "motl/core/upper_body_template.hpp"

namespace motl {

struct UpperBodyDetectorOptions {
  UpperBodyRoiOptions rois;      // step 2
  UpperBodyCropOptions crop;     // step 3, the crop (shared with build_upper_body_template)
  int evaluation_stride_px = 3;  // evaluation_stride
  int evaluation_x_steps = 5;    // x ∈ cx ± 5·stride
  int evaluation_y_steps = 1;    // y ∈ {cy, cy + stride}
  int evaluation_nr_scales = 1;  // magnifications evaluation_scale_stride^k, k < nr_scales
  double evaluation_scale_stride = 1.03;
  double evaluation_nms_threshold_lm = 0.25;   // a candidate's score must be below
  double greedy_nms_overlap_threshold = 0.3;   // silhouette IoU that suppresses
  double greedy_nms_threshold = 0.25;          // a survivor's score must be below
  double confidence_full_range_m = 4.0;        // r₀ of step 4
};

// One head candidate of the last frame, at its best window.
struct UpperBodyCandidate {
  std::uint32_t roi = 0;      // index into rois()
  int scale = 0;              // magnification evaluation_scale_stride^scale
  int column = 0;             // contour column in the crop
  // Mean squared difference to the template (lower is better); +infinity when no window of the
  // search had a non-zero median.
  double score = 0.0;
  double median_depth_m = 0.0;
  double left_px = 0.0, top_px = 0.0, size_px = 0.0;  // square image box of the window (pixel edges)
  Eigen::Vector3d optical_m = Eigen::Vector3d::Zero();  // window centre at the median depth
  Eigen::Vector2d robot_m = Eigen::Vector2d::Zero();
  double range_m = 0.0;        // ground distance from the camera
  double probability = 0.0;    // step 4, whether kept or not
  int detection = -1;          // index in the frame's detections; -1 rejected or suppressed
};

class UpperBodyDetector {
 public:
  // Throws std::invalid_argument when the template is null or invalid
  // (check_upper_body_template) or an option is out of range (stride or scales below 1, negative
  // steps, scale stride below 1, thresholds not positive, overlap outside (0, 1], range not
  // positive, crop options negative; the ROI options as UpperBodyRoiFinder).
  UpperBodyDetector(std::shared_ptr<const UpperBodyTemplate> tmpl, CameraMount mount,
                    UpperBodyDetectorOptions options = {});

  // The people of one depth image, robot frame: detector kUpperBodyRgbd, stamp = image.stamp_ns
  // (also each detection's), one Detection per person (position, probability, box = the extent of
  // its ROI's points), best score first. An empty image gives an empty frame; an inconsistent one
  // (check_depth_image: size mismatch, bad intrinsics) throws std::invalid_argument.
  DetectionFrame detect(const DepthImage& image);

  // The intermediate results of the last detect(), valid until the next call.
  const std::vector<UpperBodyRoi>& rois() const { return rois_; }
  const std::vector<UpperBodyCandidate>& candidates() const { return candidates_; }
  const UpperBodyRoiFinder& roi_finder() const { return finder_; }

  const UpperBodyTemplate& upper_body_template() const { return *template_; }
  const UpperBodyDetectorOptions& options() const { return options_; }

 private:
  void evaluate(const DepthImage& image, std::uint32_t roi, int scale, double magnification);
  double silhouette_iou(const UpperBodyCandidate& a, const UpperBodyCandidate& b) const;

  std::shared_ptr<const UpperBodyTemplate> template_;
  UpperBodyDetectorOptions options_;
  UpperBodyRoiFinder finder_;
  std::vector<UpperBodyRoi> rois_;
  std::vector<UpperBodyCandidate> candidates_;
  UpperBodyCrop crop_;
  std::vector<float> median_scratch_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint8_t> on_;  // the template's silhouette
  std::size_t on_count_ = 0;
};

}  // namespace motl
