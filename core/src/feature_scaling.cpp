#include "motl/core/feature_scaling.hpp"

#include <algorithm>
#include <cmath>

namespace motl {

FeatureScaling compute_scaling(const std::vector<const FeatureVector*>& features) {
  FeatureScaling s;
  if (features.empty()) return s;
  s.min = *features.front();
  s.max = *features.front();
  for (const FeatureVector* f : features) {
    for (std::size_t j = 0; j < kFeatureCount; ++j) {
      s.min[j] = std::min(s.min[j], (*f)[j]);
      s.max[j] = std::max(s.max[j], (*f)[j]);
    }
  }
  return s;
}

void scale_features(const FeatureScaling& scaling, const FeatureVector& x, double* out) {
  for (std::size_t j = 0; j < kFeatureCount; ++j) {
    const double lo = scaling.min[j];
    const double hi = scaling.max[j];
    double v = 0.0;
    if (hi > lo) {
      // Exact ends map exactly to -1 / +1, as svm-scale does.
      if (x[j] == scaling.min[j]) {
        v = -1.0;
      } else if (x[j] == scaling.max[j]) {
        v = 1.0;
      } else {
        v = -1.0 + 2.0 * (static_cast<double>(x[j]) - lo) / (hi - lo);
      }
    }
    out[j] = std::isfinite(v) ? v : 0.0;
  }
}

bool all_finite(const FeatureVector& x) {
  return std::all_of(x.begin(), x.end(), [](float v) { return std::isfinite(v); });
}

}  // namespace motl
