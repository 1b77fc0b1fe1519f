#include "motl/core/upper_body_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

namespace motl {
namespace {

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("upper-body detector: ") + what);
}

const UpperBodyTemplate& checked(const std::shared_ptr<const UpperBodyTemplate>& t) {
  check(t != nullptr, "no template");
  check_upper_body_template(*t);
  return *t;
}

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

UpperBodyDetector::UpperBodyDetector(std::shared_ptr<const UpperBodyTemplate> tmpl, CameraMount mount,
                                     UpperBodyDetectorOptions options)
    : template_((checked(tmpl), std::move(tmpl))), options_(options), finder_(mount, options.rois) {
  const UpperBodyDetectorOptions& o = options_;
  check(o.evaluation_stride_px >= 1, "evaluation stride below 1");
  check(o.evaluation_x_steps >= 0 && o.evaluation_y_steps >= 0, "negative search steps");
  check(o.evaluation_nr_scales >= 1 && o.evaluation_nr_scales <= 100, "scales outside [1, 100]");
  check(std::isfinite(o.evaluation_scale_stride) && o.evaluation_scale_stride >= 1.0, "scale stride below 1");
  check(positive(o.evaluation_nms_threshold_lm) && positive(o.greedy_nms_threshold), "score thresholds");
  check(o.greedy_nms_overlap_threshold > 0.0 && o.greedy_nms_overlap_threshold <= 1.0, "overlap outside (0, 1]");
  check(positive(o.confidence_full_range_m), "confidence range");
  check(o.crop.median_patch_px >= 1 && o.crop.inc_cropped_height_px >= 0 && o.crop.head_margin_px >= 0,
        "crop patch, padding or margin");
  check(std::isfinite(o.crop.depth_band_margin_m) && o.crop.depth_band_margin_m >= 0.0, "depth band margin");
  check(std::isfinite(o.crop.inc_height_ratio) && o.crop.inc_height_ratio > -1.0, "crop height ratio");
  check(std::isfinite(o.crop.profile_sigma_px) && o.crop.profile_sigma_px >= 0.0, "profile sigma");
  on_.resize(template_->values.size());
  for (std::size_t k = 0; k < on_.size(); ++k) {
    on_[k] = template_->values[k] > 0.0f ? 1 : 0;
    on_count_ += on_[k];
  }
}

// Step 3 for one ROI at one scale: the best window around each head candidate.
void UpperBodyDetector::evaluate(const DepthImage& image, std::uint32_t roi, int scale, double magnification) {
  const UpperBodyDetectorOptions& o = options_;
  const UpperBodyTemplate& t = *template_;
  const int size = t.size;
  const int stride = o.evaluation_stride_px;
  if (!crop_upper_body(image, rois_[roi].region, size, magnification, o.crop, crop_)) return;
  find_head_candidates(crop_, size, o.crop);
  const double inv_area = 1.0 / (static_cast<double>(size) * size);
  const CameraGround& ground = finder_.ground();
  const CameraIntrinsics& k = image.intrinsics;
  const double threshold = std::min(o.evaluation_nms_threshold_lm, o.greedy_nms_threshold);
  for (const HeadCandidate& head : crop_.heads) {
    UpperBodyCandidate c;
    c.roi = roi;
    c.scale = scale;
    c.column = head.column;
    c.score = std::numeric_limits<double>::infinity();
    int best_x = head.window_x, best_y = head.window_y;
    const int x_first = std::max(0, head.window_x - o.evaluation_x_steps * stride);
    const int x_last = head.window_x + o.evaluation_x_steps * stride;
    for (int dy = 0; dy <= o.evaluation_y_steps; ++dy) {
      const int y = head.window_y + dy * stride;
      if (y >= crop_.height) continue;
      for (int x = x_first; x <= x_last && x < crop_.width; x += stride) {
        const float median = window_median(crop_, x, y, size, o.crop.median_patch_px, median_scratch_);
        if (!(median > 0.0f)) continue;
        const float inv = 1.0f / median;
        double sum = 0.0;
        for (int j = 0; j < size; ++j) {
          const float* row = t.values.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(size);
          float s = 0.0f;
          for (int i = 0; i < size; ++i) {
            const float d = row[i] - crop_.at(x + i, y + j) * inv;
            s += d * d;
          }
          sum += s;
        }
        const double score = sum * inv_area;
        if (score < c.score) {
          c.score = score;
          c.median_depth_m = median;
          best_x = x;
          best_y = y;
        }
      }
    }
    c.left_px = crop_.u_px(best_x);
    c.top_px = crop_.v_px(best_y);
    c.size_px = size * crop_.scale_px;
    if (std::isfinite(c.score)) {
      // Step 4: the window's centre (pixel-centre coordinates) at the median depth.
      const double u = c.left_px + c.size_px / 2.0 - 0.5;
      const double v = c.top_px + c.size_px / 2.0 - 0.5;
      const double z = c.median_depth_m;
      c.optical_m = Eigen::Vector3d(z * (u - k.cx) / k.fx, z * (v - k.cy) / k.fy, z);
      c.robot_m = ground.robot_from_optical(c.optical_m).head<2>();
      const Eigen::Vector3d g = ground.ground_from_optical(c.optical_m);
      c.range_m = std::hypot(g.x(), g.z());
      const double fit = std::clamp(1.0 - c.score / threshold, 0.0, 1.0);
      const double ratio = o.confidence_full_range_m / std::max(c.range_m, 1e-9);
      c.probability = fit * std::min(1.0, ratio * ratio);
    }
    candidates_.push_back(c);
  }
}

// The reference's LevelOneIOU: the templates' silhouettes scaled onto the two image boxes,
// intersection over union, sampled on the smaller box's template grid.
double UpperBodyDetector::silhouette_iou(const UpperBodyCandidate& a, const UpperBodyCandidate& b) const {
  const double left = std::max(a.left_px, b.left_px);
  const double right = std::min(a.left_px + a.size_px, b.left_px + b.size_px);
  const double top = std::max(a.top_px, b.top_px);
  const double bottom = std::min(a.top_px + a.size_px, b.top_px + b.size_px);
  if (!(right > left) || !(bottom > top)) return 0.0;
  const int size = template_->size;
  const double step = std::min(a.size_px, b.size_px) / size;
  auto on = [&](const UpperBodyCandidate& c, double x, double y) {
    const int i = std::clamp(static_cast<int>((x - c.left_px) / c.size_px * size), 0, size - 1);
    const int j = std::clamp(static_cast<int>((y - c.top_px) / c.size_px * size), 0, size - 1);
    return on_[static_cast<std::size_t>(j) * static_cast<std::size_t>(size) + static_cast<std::size_t>(i)] != 0;
  };
  std::size_t both = 0;
  for (double y = top + step / 2.0; y < bottom; y += step) {
    for (double x = left + step / 2.0; x < right; x += step) both += (on(a, x, y) && on(b, x, y)) ? 1 : 0;
  }
  const double cell = step * step;
  const double area_a = static_cast<double>(on_count_) * (a.size_px / size) * (a.size_px / size);
  const double area_b = static_cast<double>(on_count_) * (b.size_px / size) * (b.size_px / size);
  const double intersection = std::min(static_cast<double>(both) * cell, std::min(area_a, area_b));
  return intersection / (area_a + area_b - intersection);
}

DetectionFrame UpperBodyDetector::detect(const DepthImage& image) {
  DetectionFrame frame;
  frame.detector = DetectorId::kUpperBodyRgbd;
  frame.stamp_ns = image.stamp_ns;
  candidates_.clear();
  order_.clear();

  // Steps 1-2: ROIs on the fixed ground plane.
  finder_.find(image, rois_);

  // Step 3: template search in every accepted ROI, at every scale.
  for (std::uint32_t r = 0; r < rois_.size(); ++r) {
    if (rois_[r].status != UpperBodyRoiStatus::kAccepted) continue;
    for (int s = 0; s < options_.evaluation_nr_scales; ++s)
      evaluate(image, r, s, std::pow(options_.evaluation_scale_stride, s));
  }

  // Step 3: greedy non-maximum suppression over the frame, best score first.
  for (std::uint32_t c = 0; c < candidates_.size(); ++c) {
    if (candidates_[c].score < options_.evaluation_nms_threshold_lm) order_.push_back(c);
  }
  std::sort(order_.begin(), order_.end(), [this](std::uint32_t a, std::uint32_t b) {
    return std::tie(candidates_[a].score, a) < std::tie(candidates_[b].score, b);
  });
  std::size_t kept = 0;
  for (std::size_t n = 0; n < order_.size(); ++n) {
    const UpperBodyCandidate& c = candidates_[order_[n]];
    bool suppressed = false;
    for (std::size_t j = 0; j < kept && !suppressed; ++j) {
      suppressed = silhouette_iou(candidates_[order_[j]], c) >= options_.greedy_nms_overlap_threshold;
    }
    if (!suppressed) order_[kept++] = order_[n];
  }
  order_.resize(kept);

  // Step 4: people in the robot frame.
  for (std::uint32_t index : order_) {
    UpperBodyCandidate& c = candidates_[index];
    if (!(c.score < options_.greedy_nms_threshold)) continue;
    Detection d;
    d.detector = DetectorId::kUpperBodyRgbd;
    d.stamp_ns = frame.stamp_ns;
    d.position_m = c.robot_m;
    d.probability = c.probability;
    d.box = rois_[c.roi].box_m;
    c.detection = static_cast<int>(frame.detections.size());
    frame.detections.push_back(d);
  }
  return frame;
}

}  // namespace motl
