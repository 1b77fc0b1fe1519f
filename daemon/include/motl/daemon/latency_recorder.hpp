#pragma once
// Latency percentiles of a pipeline stage for /status (p50/p99 over the most recent samples).
//
// Thread-safety: record() from one thread (the stage's); summary() from any thread. A mutex is
// held only to copy a sample or the window, never while the stage computes.

#include <cstddef>
#include <array>
#include <cstdint>
#include <mutex>
#include <vector>

namespace motl::daemon {

// Upper bounds (ms) of the cumulative histogram every recorder keeps over all its samples, for
// GET /metrics (a Prometheus histogram; the last bucket, +Inf, is `count`).
inline constexpr std::array<double, 12> kLatencyBucketsMs = {0.25, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};

struct LatencySummary {
  std::uint64_t count = 0;  // samples ever recorded
  double p50_ms = 0.0;      // over the window
  double p99_ms = 0.0;
  double max_ms = 0.0;
  double sum_ms = 0.0;      // of every sample ever recorded
  std::array<std::uint64_t, kLatencyBucketsMs.size()> buckets{};  // samples <= each bound, ever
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
  double sum_ms_ = 0.0;
  std::array<std::uint64_t, kLatencyBucketsMs.size()> buckets_{};  // per bucket, not cumulative
};

}  // namespace motl::daemon
