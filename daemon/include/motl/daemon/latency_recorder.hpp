#pragma once
// Latency percentiles of a pipeline stage for /status (p50/p99 over the most recent samples).
//
// Thread-safety: record() from one thread (the stage's); summary() from any thread. A mutex is
// held only to copy a sample or the window, never while the stage computes.

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

namespace motl::daemon {

struct LatencySummary {
  std::uint64_t count = 0;  // samples ever recorded
  double p50_ms = 0.0;      // over the window
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

class LatencyRecorder {
 public:
  explicit LatencyRecorder(std::size_t window = 1024) : window_(window == 0 ? 1 : window) { samples_.reserve(window_); }

  void record(double latency_ms);
  LatencySummary summary() const;

 private:
  const std::size_t window_;
  mutable std::mutex mutex_;
  std::vector<double> samples_;  // ring buffer of the last window_ samples
  std::size_t next_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace motl::daemon
