#pragma once
// Feature scaling to [-1, 1] with per-feature ranges computed on the training set (libsvm's
// svm-scale with -l -1 -u 1; reference/original-implementation.md §4 "Scaling to [-1,1]").
// The ranges travel with the model (model files store them), so prediction always applies the
// training set's ranges.
//
// Choices (differ from the paper code, which left constant features raw):
//  - A feature with min == max on the training set carries no information for that set; it is
//    mapped to 0 at training AND at prediction, so an unseen raw value (e.g. a range in metres)
//    can never dominate the RBF distance.
//  - No clipping at prediction (as svm-scale): values outside the training range map outside
//    [-1, 1], which the RBF kernel handles gracefully.
//  - A non-finite scaled value (NaN/inf input) becomes 0, the neutral value; the learner refuses
//    such samples before training, so this only guards prediction.
// All functions are pure and thread-safe.

#include <vector>

#include "motl/core/detection.hpp"

namespace motl {

struct FeatureScaling {
  FeatureVector min{};  // per-feature minimum over the training set (raw units)
  FeatureVector max{};  // per-feature maximum; max >= min
};

// Ranges of `features`. Precondition: not empty, every value finite.
FeatureScaling compute_scaling(const std::vector<const FeatureVector*>& features);

// x' = -1 + 2 (x - min) / (max - min); 0 for constant features. `out` holds kFeatureCount values.
void scale_features(const FeatureScaling& scaling, const FeatureVector& x, double* out);

bool all_finite(const FeatureVector& x);

}  // namespace motl
