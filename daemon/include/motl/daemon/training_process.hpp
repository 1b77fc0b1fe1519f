#pragma once
// One SVM training in a process of its own, so that it can be abandoned at any moment.
//
// libsvm's svm_train cannot be cancelled, and in motld it runs at SCHED_IDLE: on a busy machine
// a training that takes 0.03 s idle can take a minute, and a stop that waited for it would
// outlast systemd's TimeoutStopSec (then SIGKILL, and every sample since the last save is lost).
// So the learner starts motl-train (daemon/src/motl_train_main.cpp) with posix_spawn: the
// training request (training_request_codec.hpp) on its stdin, a pipe on its stdout, where it
// writes the serialised model (model_codec.hpp). The parent waits for it, or for `cancel_fd` to
// become readable. On cancel the trainer is SIGKILLed and reaped: the time that takes depends
// neither on the load nor on the training's size. The trainer also dies with the thread that
// started it (PR_SET_PDEATHSIG), so a SIGKILLed motld leaves no orphan training behind.
//
// Spawned, not forked: a fork of the multithreaded daemon that then allocates can wait forever
// on a lock another thread held at the fork (seen with the sanitizer runtime's allocator), and a
// fresh program has no such state. The trainer inherits no descriptor but its stdin, stdout and
// stderr (a trainer outliving a crashed motld must not keep its ports bound). The model it
// returns is validated by the same decoder as a model file (checksums), so a trainer that died
// mid-write is a failed training, never a corrupt model.
//
// Thread-safety: train_in_child may run in any number of threads (each training is its own
// process). The caller must not have SIGCHLD set to SIG_IGN.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/svm_training.hpp"

namespace motl::daemon {

struct ChildTrainingOptions {
  bool idle_priority = true;          // the trainer switches itself to SCHED_IDLE (else nice 19)
  std::chrono::milliseconds hold{0};  // test hook: the trainer waits this long before training
  std::string trainer;                // the motl-train program; empty: default_trainer_path()
};

struct ChildTrainingResult {
  enum class Outcome { kTrained, kCancelled, kFailed };
  Outcome outcome = Outcome::kFailed;
  std::shared_ptr<const Model> model;  // kTrained only
  std::string error;                   // kFailed: why (TrainingError text, a crash, a bad reply)
};

// The motl-train that belongs with the running program: libexec/motl/motl-train relative to
// its bin/ directory (installed, also unpacked elsewhere), else the one of the build tree it was
// built in, else the installed path (whose absence train_in_child then reports).
std::string default_trainer_path();

// Trains `samples` with `svm` for `iteration` in a motl-train process. Returns kCancelled as soon as
// `cancel_fd` is readable (the caller owns it, e.g. an eventfd, and keeps it readable to cancel).
// `while_waiting`, when set, is called in the caller's thread about every 50 ms meanwhile (the
// learner drains its queue there, so a long training loses no sample).
ChildTrainingResult train_in_child(const std::vector<Sample>& samples, const SvmOptions& svm, std::uint32_t iteration,
                                   const ChildTrainingOptions& options, int cancel_fd,
                                   const std::function<void()>& while_waiting = {});

}  // namespace motl::daemon
