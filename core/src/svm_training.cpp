#include "motl/core/svm_training.hpp"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include <libsvm/svm.h>

namespace motl {
namespace {

// A scaled training problem. Nodes are one contiguous block that outlives every libsvm call
// made on it; svm_train's model points into it until train_svm has copied what it needs.
struct Problem {
  FeatureScaling scaling;
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
  std::vector<double> labels;
  svm_problem problem{};
  std::uint64_t positives = 0, negatives = 0;
};

Problem make_problem(const std::vector<Sample>& samples) {
  Problem p;
  std::vector<const FeatureVector*> features;
  features.reserve(samples.size());
  for (const Sample& s : samples) {
    if (s.label == 1) {
      ++p.positives;
    } else if (s.label == -1) {
      ++p.negatives;
    } else {
      throw TrainingError("sample label must be +1 or -1, got " + std::to_string(s.label));
    }
    if (!all_finite(s.features)) throw TrainingError("sample with a non-finite feature");
    features.push_back(&s.features);
  }
  if (p.positives == 0 || p.negatives == 0) {
    throw TrainingError("training needs both classes: " + std::to_string(p.positives) + " positives, " +
                        std::to_string(p.negatives) + " negatives");
  }
  p.scaling = compute_scaling(features);
  const std::size_t n = samples.size();
  p.nodes.resize(n * (kFeatureCount + 1));
  p.rows.resize(n);
  p.labels.resize(n);
  double scaled[kFeatureCount];
  for (std::size_t i = 0; i < n; ++i) {
    scale_features(p.scaling, samples[i].features, scaled);
    svm_node* row = &p.nodes[i * (kFeatureCount + 1)];
    for (std::size_t j = 0; j < kFeatureCount; ++j) row[j] = svm_node{static_cast<int>(j) + 1, scaled[j]};
    row[kFeatureCount] = svm_node{-1, 0.0};
    p.rows[i] = row;
    p.labels[i] = samples[i].label;
  }
  p.problem.l = static_cast<int>(n);
  p.problem.y = p.labels.data();
  p.problem.x = p.rows.data();
  return p;
}

svm_parameter make_parameter(const SvmOptions& o, double c, double gamma, bool probability) {
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.degree = 3;
  param.gamma = gamma;
  param.coef0 = 0.0;
  param.cache_size = o.cache_size_mb;
  param.eps = o.eps;
  param.C = c;
  param.nr_weight = 0;
  param.weight_label = nullptr;
  param.weight = nullptr;
  param.nu = 0.5;
  param.p = 0.1;
  param.shrinking = o.shrinking ? 1 : 0;
  param.probability = probability ? 1 : 0;
  return param;
}

void check_parameter(const Problem& p, const svm_parameter& param) {
  if (const char* error = svm_check_parameter(&p.problem, &param)) {
    throw TrainingError(std::string("libsvm refused the parameters: ") + error);
  }
}

// A copy of svm_train's result into plain containers (the svm_model itself points into `p`).
ModelData copy_model(const svm_model& m, const Problem& p, double c, double gamma, std::uint32_t iteration) {
  if (m.nr_class != 2 || m.probA == nullptr || m.probB == nullptr) {
    throw TrainingError("libsvm returned a model without two classes and probability outputs");
  }
  ModelData d;
  d.iteration = iteration;
  d.positives = p.positives;
  d.negatives = p.negatives;
  d.c = c;
  d.gamma = gamma;
  d.scaling = p.scaling;
  int labels[2] = {0, 0};
  svm_get_labels(&m, labels);
  d.labels = {labels[0], labels[1]};
  d.sv_counts = {m.nSV[0], m.nSV[1]};
  const auto l = static_cast<std::size_t>(m.l);
  d.sv_coef.assign(m.sv_coef[0], m.sv_coef[0] + l);
  d.support_vectors.assign(l * kFeatureCount, 0.0);  // libsvm omits nothing of ours, but be sparse-safe
  for (std::size_t i = 0; i < l; ++i) {
    for (const svm_node* n = m.SV[i]; n->index != -1; ++n) {
      if (n->index >= 1 && n->index <= static_cast<int>(kFeatureCount)) {
        d.support_vectors[i * kFeatureCount + static_cast<std::size_t>(n->index - 1)] = n->value;
      }
    }
  }
  d.rho = m.rho[0];
  d.prob_a = m.probA[0];
  d.prob_b = m.probB[0];
  return d;
}

struct ModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};

}  // namespace

GridSearchResult grid_search(const std::vector<Sample>& samples, const SvmOptions& options) {
  init_libsvm();
  const Problem p = make_problem(samples);
  const GridSearchOptions& g = options.grid;
  if (g.folds < 2 || g.log2_c_step <= 0.0 || g.log2_gamma_step <= 0.0 || g.log2_c_min > g.log2_c_max ||
      g.log2_gamma_min > g.log2_gamma_max) {
    throw TrainingError("invalid grid search options");
  }
  GridSearchResult best{options.c, options.gamma, -1.0};
  std::vector<double> target(samples.size());
  // Grid order as grid.py: C ascending, gamma descending.
  for (double lc = g.log2_c_min; lc <= g.log2_c_max + 1e-9; lc += g.log2_c_step) {
    for (double lg = g.log2_gamma_max; lg >= g.log2_gamma_min - 1e-9; lg -= g.log2_gamma_step) {
      const double c = std::exp2(lc);
      const double gamma = std::exp2(lg);
      const svm_parameter param = make_parameter(options, c, gamma, false);
      check_parameter(p, param);
      std::srand(options.random_seed);
      svm_cross_validation(&p.problem, &param, g.folds, target.data());
      std::size_t correct = 0;
      for (std::size_t i = 0; i < samples.size(); ++i) correct += target[i] == p.labels[i] ? 1U : 0U;
      const double accuracy = static_cast<double>(correct) / static_cast<double>(samples.size());
      if (accuracy > best.accuracy) best = GridSearchResult{c, gamma, accuracy};
    }
  }
  return best;
}

Model train_svm(const std::vector<Sample>& samples, const SvmOptions& options, std::uint32_t iteration) {
  init_libsvm();
  double c = options.c;
  double gamma = options.gamma;
  if (options.grid.enabled) {
    const GridSearchResult best = grid_search(samples, options);
    c = best.c;
    gamma = best.gamma;
  }
  const Problem p = make_problem(samples);
  const svm_parameter param = make_parameter(options, c, gamma, true);
  check_parameter(p, param);
  std::unique_ptr<svm_model, ModelDeleter> trained;
  std::srand(options.random_seed);
  trained.reset(svm_train(&p.problem, &param));
  if (!trained) throw TrainingError("libsvm returned no model");
  // free_sv == 0: destroying `trained` frees libsvm's arrays, not our nodes in `p`.
  return Model(copy_model(*trained, p, c, gamma, iteration));
}

}  // namespace motl
