#pragma once
// Batch Incremental Training (ARCHITECTURE.md "Learning"; Yan et al. 2018 §III): samples from
// the label generator are collected; every `batch_positives` new positives AND
// `batch_negatives` new negatives (1:1 by default) an iteration is due, and the SVM is retrained
// on all samples kept so far. Each batch takes exactly its quota of each class (as the paper's
// code): negatives arrive far faster than positives (every revolution has clutter), and without
// the quota the training set would be mostly negatives; with it iteration I trains on
// I·batch_positives + I·batch_negatives samples (2,100 + 2,100 at I = 7). Learning halts after `max_iterations`, or when the stability of
// the classifier stops growing (below).
//
// Stability (the reference documents give the definition only as ARCHITECTURE.md's
// "stability(I) = sum_i |u_i - u_{i+1}| over a validation set"; this is our reading of the
// paper's Eqs. 8-10): u_i(x) is P(human | x) of iteration i's classifier on a validation sample
// x. The change of iteration I is
//     delta(I) = 1/|V| * sum_{x in V} |u_{I-1}(x) - u_I(x)|          (mean absolute change)
// and stability(I) = sum_{i=1}^{I-1} delta(i+1), i.e. stability(1) = 0 and
// stability(I) = stability(I-1) + delta(I). It grows by less and less as consecutive classifiers
// agree; learning halts when its growth delta(I) < stability_min_growth. Normalising by |V|
// makes the threshold independent of the validation set size.
// Validation set V: the first `validation_per_class` positives and negatives received before
// the first iteration, frozen from then on (they are also training samples; V measures how much
// the classifier still moves, not its accuracy).
//
// Bounded store, deterministic eviction: each class keeps at most max_samples / 2 samples by
// reservoir sampling (Vitter's algorithm R) driven by a splitmix64 generator whose state is part
// of LearnerState. The kept set is a uniform sample of everything seen, and the same input
// sequence always keeps the same samples, across restarts too.
//
// No threads, no I/O: runs synchronously (deterministic replay) or inside the learner thread.
// Thread-safety: thread-compatible (one thread at a time).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/svm_training.hpp"

namespace motl {

struct LearnerOptions {
  std::size_t batch_positives = 300;
  std::size_t batch_negatives = 300;
  std::uint32_t max_iterations = 10;      // the paper reports 7 on its 19-minute sequence
  std::size_t max_samples = 6000;         // store bound, half per class
  std::size_t validation_per_class = 300;
  bool halt_on_stability = true;
  double stability_min_growth = 0.005;    // mean |delta P(human)| per validation sample
  std::uint64_t reservoir_seed = 0x4D4F544CULL;
  // Negatives paced by the positives: a negative is taken into the batch only while the batch's
  // negatives are no more than `pace_slack` ahead of its positives (in the batch quotas' ratio).
  // Negatives come every revolution, positives only when a trajectory ends; without pacing a
  // batch's negatives are the first few seconds' (the surplus is kQuotaFull), with it they are
  // spread over the same minutes as its positives. A trajectory's negatives (the N-expert's and
  // the P-expert's rejected movers, Sample::from_trajectory) are human-sized and few: they are
  // never paced out, and the volume filter's give way to them. false: the paper's first-come
  // quota.
  bool pace_negatives = true;
  std::size_t pace_slack = 20;
  SvmOptions svm;
};

// Everything the learner needs to resume after a restart (persisted as the sample store).
struct LearnerState {
  std::uint32_t iteration = 0;          // iterations completed
  bool halted = false;
  std::uint64_t positives_seen = 0;     // accepted samples ever received, per class
  std::uint64_t negatives_seen = 0;
  std::uint64_t batch_positives = 0;    // received since the last iteration
  std::uint64_t batch_negatives = 0;
  std::uint64_t rng_state = 0;
  std::vector<Sample> positives;        // the bounded store
  std::vector<Sample> negatives;
  std::vector<Sample> validation;
  std::vector<double> stability;        // stability(I) after iteration I, at index I-1
};

// kQuotaFull: the current batch already holds its quota of this class (the paper's 1:1 batches:
// the surplus of the more frequent class waits for the next batch, i.e. is not used).
// kPaced: a negative ahead of the batch's positives (LearnerOptions::pace_negatives), not used.
enum class AddResult { kStored, kNotKept, kQuotaFull, kPaced, kRejected, kHalted };

struct TrainingJob {
  std::uint32_t iteration = 0;          // the iteration this job produces
  std::vector<Sample> samples;          // positives then negatives, in store order
  std::uint64_t batch_positives = 0;    // the batch it consumed (abandon() gives it back)
  std::uint64_t batch_negatives = 0;
};

struct IterationReport {
  std::uint32_t iteration = 0;
  std::size_t samples = 0;
  std::optional<double> delta;          // delta(I); empty without a previous classifier
  double stability = 0.0;
  bool halted = false;
};

class BatchLearner {
 public:
  explicit BatchLearner(LearnerOptions options);
  // Resumes from a persisted state; `model` is the last classifier (nullptr if none could be
  // loaded), used for the next delta.
  BatchLearner(LearnerOptions options, LearnerState state, const Model* model);

  // Refuses labels other than +/-1 and non-finite features (kRejected); after halting every
  // sample is kHalted. kNotKept: counted, but the reservoir did not keep it. kQuotaFull: the
  // batch already has batch_positives (batch_negatives) of the sample's class.
  AddResult add(const Sample& sample);
  bool iteration_due() const;
  // Precondition: iteration_due(). Copies the store and starts a new batch.
  TrainingJob take_job();
  // Records the classifier `job` produced: stability, halting.
  IterationReport complete(const TrainingJob& job, const Model& model);
  // The job will never complete (motld stopped during its training): adds its batch back to the
  // current one, so the iteration is due again at once, after a restart too.
  void abandon(const TrainingJob& job);
  // take_job + train_svm + complete, for synchronous use. Throws TrainingError (the batch is
  // consumed either way; the next batch retries).
  std::shared_ptr<const Model> run_iteration(IterationReport* report = nullptr);

  const LearnerState& state() const { return state_; }
  const LearnerOptions& options() const { return options_; }
  // New quotas, halting rule and SVM parameters from the next sample and training on (a live
  // reload). The store's bounds (max_samples, validation_per_class) and the reservoir seed stay:
  // the kept samples were chosen under them. A halted learner stays halted.
  void set_options(const LearnerOptions& options);

 private:
  std::vector<double> validation_outputs(const Model& model) const;
  LearnerOptions options_;
  LearnerState state_;
  std::vector<double> previous_outputs_;  // u_{I}(V) of the latest classifier; empty if none
};

}  // namespace motl
