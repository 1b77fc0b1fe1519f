#include "motl/core/batch_learner.hpp"

#include <cmath>

#include "motl/core/splitmix64.hpp"

namespace motl {
namespace {

std::size_t count_label(const std::vector<Sample>& samples, std::int8_t label) {
  std::size_t n = 0;
  for (const Sample& s : samples) n += s.label == label ? 1U : 0U;
  return n;
}

}  // namespace

void BatchLearner::set_options(const LearnerOptions& options) {
  LearnerOptions next = options;
  next.max_samples = options_.max_samples;
  next.validation_per_class = options_.validation_per_class;
  next.reservoir_seed = options_.reservoir_seed;
  options_ = std::move(next);
}

BatchLearner::BatchLearner(LearnerOptions options) : options_(std::move(options)) {
  state_.rng_state = options_.reservoir_seed;
}

BatchLearner::BatchLearner(LearnerOptions options, LearnerState state, const Model* model)
    : options_(std::move(options)), state_(std::move(state)) {
  if (model != nullptr && !state_.validation.empty()) previous_outputs_ = validation_outputs(*model);
  if (state_.iteration >= options_.max_iterations) state_.halted = true;
}

AddResult BatchLearner::add(const Sample& sample) {
  if (state_.halted) return AddResult::kHalted;
  if ((sample.label != 1 && sample.label != -1) || !all_finite(sample.features)) return AddResult::kRejected;
  const bool positive = sample.label == 1;
  std::uint64_t& batch = positive ? state_.batch_positives : state_.batch_negatives;
  if (batch >= (positive ? options_.batch_positives : options_.batch_negatives)) return AddResult::kQuotaFull;
  if (!positive && !sample.from_trajectory && options_.pace_negatives &&
      static_cast<double>(state_.batch_negatives) * static_cast<double>(options_.batch_positives) >=
          (static_cast<double>(state_.batch_positives) + static_cast<double>(options_.pace_slack)) *
              static_cast<double>(options_.batch_negatives)) {
    return AddResult::kPaced;
  }
  std::vector<Sample>& store = positive ? state_.positives : state_.negatives;
  std::uint64_t& seen = positive ? state_.positives_seen : state_.negatives_seen;
  ++seen;
  ++batch;
  // Validation set: the first samples of each class, frozen at the first iteration.
  if (state_.iteration == 0 && count_label(state_.validation, sample.label) < options_.validation_per_class) {
    state_.validation.push_back(sample);
  }
  // Algorithm R: the n-th sample replaces a uniformly chosen slot with probability capacity/n.
  const std::size_t capacity = options_.max_samples / 2;
  if (store.size() < capacity) {
    store.push_back(sample);
    return AddResult::kStored;
  }
  const std::uint64_t j = splitmix64(state_.rng_state) % seen;
  if (j < capacity) {
    store[static_cast<std::size_t>(j)] = sample;
    return AddResult::kStored;
  }
  return AddResult::kNotKept;
}

bool BatchLearner::iteration_due() const {
  return !state_.halted && state_.batch_positives >= options_.batch_positives &&
         state_.batch_negatives >= options_.batch_negatives;
}

TrainingJob BatchLearner::take_job() {
  TrainingJob job;
  job.iteration = state_.iteration + 1;
  job.samples.reserve(state_.positives.size() + state_.negatives.size());
  job.samples.insert(job.samples.end(), state_.positives.begin(), state_.positives.end());
  job.samples.insert(job.samples.end(), state_.negatives.begin(), state_.negatives.end());
  job.batch_positives = state_.batch_positives;
  job.batch_negatives = state_.batch_negatives;
  state_.batch_positives = 0;
  state_.batch_negatives = 0;
  return job;
}

void BatchLearner::abandon(const TrainingJob& job) {
  state_.batch_positives += job.batch_positives;
  state_.batch_negatives += job.batch_negatives;
}

std::vector<double> BatchLearner::validation_outputs(const Model& model) const {
  std::vector<double> u;
  u.reserve(state_.validation.size());
  for (const Sample& s : state_.validation) u.push_back(model.predict_probability(s.features));
  return u;
}

IterationReport BatchLearner::complete(const TrainingJob& job, const Model& model) {
  IterationReport report;
  report.iteration = job.iteration;
  report.samples = job.samples.size();
  const double previous = state_.stability.empty() ? 0.0 : state_.stability.back();
  std::vector<double> u = validation_outputs(model);
  double stability = previous;
  if (!previous_outputs_.empty() && previous_outputs_.size() == u.size() && !u.empty()) {
    double sum = 0.0;
    for (std::size_t i = 0; i < u.size(); ++i) sum += std::abs(previous_outputs_[i] - u[i]);
    report.delta = sum / static_cast<double>(u.size());
    stability += *report.delta;  // stability(I) = stability(I-1) + delta(I)
  }
  state_.iteration = job.iteration;
  state_.stability.push_back(stability);
  previous_outputs_ = std::move(u);
  const bool stopped_growing = options_.halt_on_stability && report.delta && *report.delta < options_.stability_min_growth;
  if (stopped_growing || state_.iteration >= options_.max_iterations) state_.halted = true;
  report.stability = stability;
  report.halted = state_.halted;
  return report;
}

std::shared_ptr<const Model> BatchLearner::run_iteration(IterationReport* report) {
  const TrainingJob job = take_job();
  auto model = std::make_shared<const Model>(train_svm(job.samples, options_.svm, job.iteration));
  const IterationReport r = complete(job, *model);
  if (report != nullptr) *report = r;
  return model;
}

}  // namespace motl
