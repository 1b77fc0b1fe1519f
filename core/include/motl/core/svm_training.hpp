#pragma once
// Training the 3D human classifier (libsvm C-SVC, RBF, probability outputs), and the optional
// grid search by cross-validation. Slow (seconds at a few thousand samples, reference/
// reliability-and-performance.md §3b): call it off the hot path (the learner thread).
//
// Determinism: with probability = 1, svm_train shuffles with the C library's rand() for its
// internal 5-fold Platt calibration, and svm_cross_validation shuffles with rand() too. Every
// libsvm call here is preceded by srand(random_seed), so the same samples and options give the
// same model, byte for byte. Side effect: rand()'s sequence is reset for the whole process
// (nothing else in MOTL uses rand()).
//
// Thread-safety: not reentrant, because of that global rand(): train from one thread at a time.
// MOTL trains only in the learner thread (motld) or synchronously (motl run, motl eval);
// prediction (Model::predict_probability) is safe from any number of threads meanwhile.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/svm_model.hpp"

namespace motl {

// Cross-validation grid over log2 C and log2 gamma (grid.py's defaults: C 2^-5..2^15 step 2,
// gamma 2^3..2^-15 step -2, 5 folds, 110 combinations). Off by default: at 4,200 samples it
// costs ~110 trainings.
struct GridSearchOptions {
  bool enabled = false;
  int folds = 5;
  double log2_c_min = -5.0, log2_c_max = 15.0, log2_c_step = 2.0;
  double log2_gamma_min = -15.0, log2_gamma_max = 3.0, log2_gamma_step = 2.0;
};

// Defaults are the paper code's constructor values (reference/original-implementation.md §4).
struct SvmOptions {
  double c = 8.0;
  double gamma = 0.02;        // the code's choice; libsvm's default would be 1/61
  double cache_size_mb = 256.0;
  double eps = 1e-3;          // stopping tolerance
  bool shrinking = false;
  std::uint32_t random_seed = 1;  // srand() seed before every libsvm training call
  GridSearchOptions grid;
};

// Degenerate training sets (empty, one class only, non-finite features, labels other than
// +1/-1) and libsvm parameter errors: no model is built.
class TrainingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GridSearchResult {
  double c = 0.0;
  double gamma = 0.0;
  double accuracy = 0.0;  // cross-validation accuracy of the best pair, in [0, 1]
};

// Ranges from `samples`, scales them to [-1, 1], trains, and copies the result into a Model
// that owns its data (ModelData::iteration = iteration). Probability outputs are always on:
// P(human) is what the label generator and the detector use. Throws TrainingError.
Model train_svm(const std::vector<Sample>& samples, const SvmOptions& options, std::uint32_t iteration);

// Best (C, gamma) by k-fold cross-validation accuracy over options.grid (probability off during
// the search, as grid.py). Ties keep the first pair in grid order. Throws TrainingError.
GridSearchResult grid_search(const std::vector<Sample>& samples, const SvmOptions& options);

}  // namespace motl
