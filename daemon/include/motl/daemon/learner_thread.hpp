#pragma once
// The learner thread (ARCHITECTURE.md "Data flow and threads"): the only place that trains.
//
//   [label generator thread] push(sample) -> SPSC queue (full: counted drop, never blocks)
//   [learner thread]  pops into BatchLearner; when an iteration is due trains (libsvm, seconds),
//                     publishes the new model through the ModelSlot, saves it and the sample
//                     store (model_store.hpp)
//
// Training runs in a child process (training_process.hpp) at SCHED_IDLE (runs only when a core
// is otherwise idle, so detection and tracking always win; nice 19 if the kernel refuses); the
// learner thread itself keeps the normal priority, so draining, saving and stopping are never
// starved. stop() does not wait for a training in progress: it kills the child, discards its
// result (the last published model stays the model on disk), gives the batch back (the
// iteration is due again after a restart) and saves the sample store. The time stop() takes is
// a kill, a reap and one save of the bounded store, independent of load and training size.
// The sample store is saved after every iteration, every `save_every_samples` accepted samples
// and at stop, so at most that many samples are lost on a crash. A failing save (full or
// read-only disk) is retried with a growing back-off (save_retry_min .. save_retry_max), not at
// every poll, and logged once when saving starts failing and once when it works again.
//
// Thread-safety: construct, start() and stop() from one thread (the main thread). push() from
// exactly one producer thread. stats() from any thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "motl/core/batch_learner.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/model_slot.hpp"
#include "motl/drivers/doorbell.hpp"
#include "motl/drivers/spsc_queue.hpp"

namespace motl::daemon {

struct LearnerThreadOptions {
  LearnerOptions learner;
  std::size_t queue_capacity = 8192;       // samples; minutes of labelling at realistic rates
  std::size_t save_every_samples = 600;    // sample store save period, accepted samples
  bool save_every_iteration = false;       // also keep model-<iteration>.bin
  bool idle_priority = true;               // the training process runs at SCHED_IDLE
  // The longest idle wait: a sample, stop() and reconfigure() wake the thread at once (a
  // doorbell); this bounds only how late a failed save is retried.
  std::chrono::milliseconds poll_period{1000};
  std::chrono::milliseconds training_hold{0};  // test hook: each training waits this long first
  std::chrono::milliseconds save_retry_min{1000};    // first retry after a failed periodic save
  std::chrono::milliseconds save_retry_max{300000};  // the back-off doubles up to this
};

struct LearnerStats {
  std::uint32_t iteration = 0;
  std::uint64_t positives = 0;          // kept in the store
  std::uint64_t negatives = 0;
  std::uint64_t positives_seen = 0;     // accepted ever
  std::uint64_t negatives_seen = 0;
  std::uint64_t samples_received = 0;   // popped from the queue
  std::uint64_t samples_dropped = 0;    // queue full
  std::uint64_t samples_rejected = 0;   // invalid label or non-finite features
  std::uint64_t samples_after_halt = 0;
  std::uint64_t training_failures = 0;
  std::uint64_t trainings_abandoned = 0;  // a stop came during the training
  std::uint64_t save_failures = 0;
  bool saving_failed = false;           // the last save of the sample store failed
  double last_training_s = 0.0;         // duration of the last training (steady clock)
  double stability = 0.0;
  bool training = false;
  bool iteration_due = false;           // a batch is complete and waits for its training
  bool halted = false;
  std::string model_source;             // file the model was loaded from at start, if any
  std::string last_error;
};

class LearnerThread {
 public:
  LearnerThread(LearnerThreadOptions options, ModelSlot& slot, std::filesystem::path state_dir);
  ~LearnerThread();
  LearnerThread(const LearnerThread&) = delete;
  LearnerThread& operator=(const LearnerThread&) = delete;

  // Creates the state directory and checks that it takes a file (std::runtime_error naming it
  // when not), removes stale temp files, loads the sample store and the latest model (refused
  // files are reported in stats().last_error and skipped), publishes the model, starts the thread.
  void start();
  // Abandons a training in progress (above), drains the queue, saves the sample store, joins.
  void stop();
  // Producer thread only. False (and counted as dropped) when the queue is full.
  bool push(const Sample& sample);
  // Producer thread only: blocks until every sample pushed so far is taken and every iteration
  // they made due is trained (an offline run's end: `motl run` learns all of its recording before
  // it stops; a daemon's stop() does not wait).
  void wait_until_idle();
  LearnerStats stats() const;
  // Any thread: the learner takes these options (BatchLearner::set_options) before its next
  // sample or training; a training in progress finishes with the old ones.
  void reconfigure(const LearnerOptions& options);

 private:
  void apply_reconfigure();
  void run();
  // Queue -> learner; stops at a due iteration unless called during a training.
  void drain(bool stop_when_due = true);
  void take_remaining();  // at stop: every queued sample into the learner, whatever is due
  void train_once();
  void save_state();
  void set_error(const std::string& message);

  LearnerThreadOptions options_;
  ModelSlot& slot_;
  std::filesystem::path state_dir_;
  SpscQueue<Sample> queue_;
  std::atomic<std::uint64_t> dropped_{0};
  std::uint64_t pushed_ = 0;  // producer thread only
  std::unique_ptr<BatchLearner> learner_;  // learner thread only (after start())
  std::size_t unsaved_samples_ = 0;
  std::chrono::steady_clock::time_point save_retry_at_{};  // no periodic save before this
  std::chrono::milliseconds save_backoff_{0};              // 0 while saves succeed

  mutable std::mutex stats_mutex_;  // guards stats_; held only to copy
  LearnerStats stats_;

  std::mutex stop_mutex_;
  Doorbell bell_;  // rung by push(), stop() and reconfigure()
  bool stop_requested_ = false;
  std::optional<LearnerOptions> reconfigure_;  // guarded by stop_mutex_
  int cancel_fd_ = -1;  // eventfd, readable once stop() was called: cancels a training
  std::thread thread_;
};

}  // namespace motl::daemon
