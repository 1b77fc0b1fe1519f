#include "motl/core/average_precision.hpp"

#include <algorithm>

namespace motl {

std::vector<PrPoint> precision_recall_curve(std::vector<ScoredDetection> detections, std::size_t positives) {
  std::stable_sort(detections.begin(), detections.end(),
                   [](const ScoredDetection& a, const ScoredDetection& b) { return a.score > b.score; });
  std::vector<PrPoint> curve;
  curve.reserve(detections.size());
  std::size_t tp = 0;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (detections[i].true_positive) ++tp;
    PrPoint p;
    p.recall = positives == 0 ? 0.0 : static_cast<double>(tp) / static_cast<double>(positives);
    p.precision = static_cast<double>(tp) / static_cast<double>(i + 1);
    p.score = detections[i].score;
    curve.push_back(p);
  }
  return curve;
}

double average_precision(const std::vector<PrPoint>& curve) {
  if (curve.empty()) return 0.0;
  // Envelope from the right: precision at each point becomes the best precision at any
  // higher recall (VOC devkit VOCap.m).
  std::vector<double> precision(curve.size());
  double best = 0.0;
  for (std::size_t i = curve.size(); i-- > 0;) {
    best = std::max(best, curve[i].precision);
    precision[i] = best;
  }
  double ap = 0.0;
  double previous_recall = 0.0;
  for (std::size_t i = 0; i < curve.size(); ++i) {
    ap += (curve[i].recall - previous_recall) * precision[i];
    previous_recall = curve[i].recall;
  }
  return ap;
}

}  // namespace motl
