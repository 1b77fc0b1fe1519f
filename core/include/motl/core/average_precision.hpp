#pragma once
// Detection metrics of the evaluation (ARCHITECTURE.md "Evaluation"; reference
// tracking-and-detectors.md §4.2): PASCAL VOC all-point average precision and the
// precision-recall curve it integrates. Pure.

#include <cstddef>
#include <vector>

namespace motl {

// One scored detection: its classifier score and whether it matched a ground-truth object.
struct ScoredDetection {
  double score = 0.0;
  bool true_positive = false;
};

struct PrPoint {
  double recall = 0.0;
  double precision = 0.0;
  double score = 0.0;  // threshold at which this point is reached
};

// The precision-recall curve from detections sorted by descending score (ties broken by input
// order, so the result is deterministic). `positives` is the number of ground-truth objects
// that count (don't-care objects excluded); detections that matched a don't-care object must
// have been removed by the caller.
std::vector<PrPoint> precision_recall_curve(std::vector<ScoredDetection> detections, std::size_t positives);

// VOC 2010+ all-point AP: the area under the precision-recall curve after making precision
// monotonically decreasing (precision at recall r = max precision at any recall >= r).
// 0 when there are no positives.
double average_precision(const std::vector<PrPoint>& curve);

}  // namespace motl
