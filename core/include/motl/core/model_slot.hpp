#pragma once
// The model slot (ARCHITECTURE.md "Data flow"): where the learner publishes each new classifier
// and the 3D pipeline picks it up. Readers take one snapshot per revolution and keep using it
// for the whole revolution; publishing never waits for readers and readers never wait for the
// trainer (a publish only swaps a pointer).
//
// Implementation: std::atomic_load/std::atomic_store on a std::shared_ptr (the C++17 free
// functions; libstdc++ guards them with a small pool of mutexes held only for the pointer copy).
// The last holder of a snapshot frees the old model, possibly a reader thread: freeing is a few
// heap frees, no I/O.
//
// Thread-safety: thread-safe; any number of readers and writers.

#include <atomic>
#include <memory>

namespace motl {

template <typename T>
class BasicModelSlot {
 public:
  BasicModelSlot() = default;
  explicit BasicModelSlot(std::shared_ptr<const T> initial) : current_(std::move(initial)) {}
  BasicModelSlot(const BasicModelSlot&) = delete;
  BasicModelSlot& operator=(const BasicModelSlot&) = delete;

  // The current model, or nullptr before the first one (no classifier yet: the 3D detector
  // reports its clusters without a probability).
  std::shared_ptr<const T> snapshot() const { return std::atomic_load_explicit(&current_, std::memory_order_acquire); }
  void publish(std::shared_ptr<const T> model) {
    std::atomic_store_explicit(&current_, std::move(model), std::memory_order_release);
  }

 private:
  std::shared_ptr<const T> current_;
};

class Model;
using ModelSlot = BasicModelSlot<Model>;

}  // namespace motl
