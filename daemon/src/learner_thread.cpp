#include "motl/daemon/learner_thread.hpp"
#include "motl/drivers/thread_name.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <spdlog/spdlog.h>

#include "motl/daemon/model_store.hpp"
#include "motl/daemon/training_process.hpp"

namespace motl::daemon {

LearnerThread::LearnerThread(LearnerThreadOptions options, ModelSlot& slot, std::filesystem::path state_dir)
    : options_(std::move(options)), slot_(slot), state_dir_(std::move(state_dir)), queue_(options_.queue_capacity) {
  cancel_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (cancel_fd_ < 0) throw std::system_error(errno, std::generic_category(), "learner: eventfd");
}

LearnerThread::~LearnerThread() {
  stop();
  ::close(cancel_fd_);
}

void LearnerThread::set_error(const std::string& message) {
  spdlog::error("learner: {}", message);
  std::lock_guard<std::mutex> lock(stats_mutex_);
  stats_.last_error = message;
}

void LearnerThread::start() {
  // A state directory that cannot take files would fail every save later, quietly: refuse now.
  std::error_code ec;
  std::filesystem::create_directories(state_dir_, ec);
  if (ec) throw std::runtime_error("cannot create state directory " + state_dir_.string() + ": " + ec.message());
  const std::filesystem::path probe = state_dir_ / ".motl-write-test";
  try {
    write_file_atomically(probe, {});
  } catch (const StoreError& e) {
    throw std::runtime_error("cannot write in state directory " + state_dir_.string() + ": " + e.what());
  }
  std::filesystem::remove(probe, ec);
  if (const std::size_t stale = remove_stale_temp_files(state_dir_); stale > 0) {
    spdlog::warn("learner: removed {} temp file(s) left by an interrupted save in {}", stale, state_dir_.string());
  }
  LoadedModel model = load_latest_model(state_dir_);
  for (const std::string& refused : model.refused) set_error("refused " + refused);
  LoadedLearnerState state = load_learner_state(state_dir_);
  for (const std::string& refused : state.refused) set_error("refused " + refused);
  if (state.state) {
    // Resume; the model's iteration can be one ahead when a crash fell between the two saves.
    if (model.model && model.model->iteration() > state.state->iteration) {
      spdlog::warn("learner: model iteration {} is newer than the sample store's {}", model.model->iteration(),
                   state.state->iteration);
    }
    learner_ = std::make_unique<BatchLearner>(options_.learner, std::move(*state.state), model.model.get());
    spdlog::info("learner: resumed from {}: iteration {}, {} positives, {} negatives", state.path.string(),
                 learner_->state().iteration, learner_->state().positives.size(), learner_->state().negatives.size());
  } else {
    learner_ = std::make_unique<BatchLearner>(options_.learner);
  }
  if (model.model) {
    slot_.publish(model.model);
    spdlog::info("learner: loaded model iteration {} from {}", model.model->iteration(), model.path.string());
  }
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    stats_.model_source = model.model ? model.path.string() : std::string();
    const LearnerState& s = learner_->state();
    stats_.iteration = s.iteration;
    stats_.positives = s.positives.size();
    stats_.negatives = s.negatives.size();
    stats_.positives_seen = s.positives_seen;
    stats_.negatives_seen = s.negatives_seen;
    stats_.halted = s.halted;
    stats_.stability = s.stability.empty() ? 0.0 : s.stability.back();
  }
  stop_requested_ = false;
  std::uint64_t pending = 0;
  (void)::read(cancel_fd_, &pending, sizeof pending);  // a restart after stop()
  thread_ = std::thread([this] {
    set_thread_name("motl-learner");
    run();
  });
}

void LearnerThread::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    stop_requested_ = true;
  }
  bell_.ring();
  const std::uint64_t one = 1;
  if (::write(cancel_fd_, &one, sizeof one) != static_cast<ssize_t>(sizeof one))
    spdlog::warn("learner: cannot signal the training process to stop: {}", std::strerror(errno));
  thread_.join();
}

bool LearnerThread::push(const Sample& sample) {
  if (queue_.try_push(sample)) {
    ++pushed_;
    bell_.ring();
    return true;
  }
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void LearnerThread::wait_until_idle() {
  for (;;) {
    const LearnerStats s = stats();
    if (s.samples_received >= pushed_ && !s.training && !s.iteration_due) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

LearnerStats LearnerThread::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  LearnerStats copy = stats_;
  copy.samples_dropped = dropped_.load(std::memory_order_relaxed);
  return copy;
}

void LearnerThread::drain(bool stop_when_due) {
  Sample sample;
  std::uint64_t received = 0, rejected = 0, after_halt = 0;
  while (queue_.try_pop(sample)) {
    ++received;
    switch (learner_->add(sample)) {
      case AddResult::kStored:
      case AddResult::kNotKept:
        ++unsaved_samples_;
        break;
      case AddResult::kQuotaFull:
      case AddResult::kPaced:
        break;
      case AddResult::kRejected:
        ++rejected;
        break;
      case AddResult::kHalted:
        ++after_halt;
        break;
    }
    if (stop_when_due && learner_->iteration_due()) break;  // train before taking more, as the synchronous mode
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const LearnerState& s = learner_->state();
  stats_.samples_received += received;
  stats_.iteration_due = learner_->iteration_due();
  stats_.samples_rejected += rejected;
  stats_.samples_after_halt += after_halt;
  stats_.positives = s.positives.size();
  stats_.negatives = s.negatives.size();
  stats_.positives_seen = s.positives_seen;
  stats_.negatives_seen = s.negatives_seen;
}

void LearnerThread::save_state() {
  try {
    save_learner_state(state_dir_, learner_->state());
    unsaved_samples_ = 0;
    if (save_backoff_.count() > 0) {
      spdlog::info("learner: the sample store is saved again in {}", state_dir_.string());
      save_backoff_ = std::chrono::milliseconds(0);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      stats_.saving_failed = false;
    }
  } catch (const std::exception& e) {
    const bool first = save_backoff_.count() == 0;
    save_backoff_ = first ? options_.save_retry_min : std::min(2 * save_backoff_, options_.save_retry_max);
    save_retry_at_ = std::chrono::steady_clock::now() + save_backoff_;
    const std::string message = std::string("sample store not saved (samples stay in memory; retrying with "
                                            "back-off up to ") +
                                std::to_string(options_.save_retry_max.count() / 1000) + " s): " + e.what();
    if (first) set_error(message);  // once per change of state, not at every retry
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.save_failures;
    stats_.saving_failed = true;
    stats_.last_error = message;
  }
}

void LearnerThread::train_once() {
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    stats_.training = true;
  }
  const auto started = std::chrono::steady_clock::now();
  const TrainingJob job = learner_->take_job();
  ChildTrainingOptions child;
  child.idle_priority = options_.idle_priority;
  child.hold = options_.training_hold;
  // Samples keep coming during a training (seconds at SCHED_IDLE on a busy machine): they go
  // into the next batch, as they would after it; the queue never fills meanwhile.
  ChildTrainingResult trained = train_in_child(job.samples, options_.learner.svm, job.iteration, child, cancel_fd_,
                                               [this] { drain(false); });
  if (trained.outcome == ChildTrainingResult::Outcome::kCancelled) {
    // Samples that waited during the training join the batch given back: none is lost to the quota.
    take_remaining();
    learner_->abandon(job);
    const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    spdlog::info("learner: iteration {} abandoned after {:.2f} s of training: stopping (it is due again at the "
                 "next start)", job.iteration, after_s);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.trainings_abandoned;
    stats_.training = false;
    stats_.iteration_due = learner_->iteration_due();
    return;
  }
  if (trained.outcome == ChildTrainingResult::Outcome::kFailed) {
    {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.training_failures;
      stats_.training = false;
      stats_.iteration_due = learner_->iteration_due();
    }
    set_error("iteration " + std::to_string(job.iteration) + " not trained: " + trained.error);
    return;
  }
  const std::shared_ptr<const Model> model = std::move(trained.model);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const IterationReport report = learner_->complete(job, *model);
  slot_.publish(model);  // detection picks it up at its next revolution
  spdlog::info("learner: iteration {} trained on {} samples in {:.2f} s, {} support vectors, stability {:.4f}{}",
               report.iteration, report.samples, seconds, model->support_vector_count(), report.stability,
               report.halted ? " (halted)" : "");
  try {
    save_model(state_dir_, *model, options_.save_every_iteration);
  } catch (const std::exception& e) {
    {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.save_failures;
    }
    set_error(std::string("model not saved (the previous file stays): ") + e.what());
  }
  save_state();
  std::lock_guard<std::mutex> lock(stats_mutex_);
  stats_.training = false;
  stats_.iteration_due = learner_->iteration_due();
  stats_.iteration = report.iteration;
  stats_.last_training_s = seconds;
  stats_.stability = report.stability;
  stats_.halted = report.halted;
}

void LearnerThread::reconfigure(const LearnerOptions& options) {
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    reconfigure_ = options;
  }
  bell_.ring();
}

void LearnerThread::apply_reconfigure() {
  std::optional<LearnerOptions> next;
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    next.swap(reconfigure_);
  }
  if (!next || !learner_) return;
  learner_->set_options(*next);
  options_.learner = learner_->options();
  spdlog::info("learner: reconfigured: batches +{} -{}, max_iterations {}, svm C {} gamma {}",
               options_.learner.batch_positives, options_.learner.batch_negatives, options_.learner.max_iterations,
               options_.learner.svm.c, options_.learner.svm.gamma);
}

void LearnerThread::run() {
  for (;;) {
    apply_reconfigure();
    drain();
    bool stopping = false;
    {
      std::lock_guard<std::mutex> lock(stop_mutex_);
      stopping = stop_requested_;
    }
    if (!stopping && learner_->iteration_due()) {
      train_once();
      continue;
    }
    if (stopping) break;
    if (unsaved_samples_ >= options_.save_every_samples && std::chrono::steady_clock::now() >= save_retry_at_)
      save_state();
    bell_.wait_for(options_.poll_period, [this] {
      if (queue_.front() != nullptr) return true;
      std::lock_guard<std::mutex> lock(stop_mutex_);
      return stop_requested_ || reconfigure_.has_value();
    });
  }
  // Samples that arrived before stop: keep them (no training at stop: it could take seconds).
  take_remaining();
  save_state();
}

void LearnerThread::take_remaining() {
  Sample sample;
  while (queue_.try_pop(sample)) {
    if (learner_->add(sample) != AddResult::kRejected) ++unsaved_samples_;
  }
}

}  // namespace motl::daemon
