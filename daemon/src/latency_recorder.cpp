#include "motl/daemon/latency_recorder.hpp"

#include <algorithm>
#include <cmath>

namespace motl::daemon {

void LatencyRecorder::record(double latency_ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.size() < window_) {
    samples_.push_back(latency_ms);
  } else {
    samples_[next_] = latency_ms;
  }
  next_ = (next_ + 1) % window_;
  ++count_;
  sum_ms_ += latency_ms;
  const auto bucket = std::lower_bound(kLatencyBucketsMs.begin(), kLatencyBucketsMs.end(), latency_ms);
  if (bucket != kLatencyBucketsMs.end()) ++buckets_[static_cast<std::size_t>(bucket - kLatencyBucketsMs.begin())];
}

LatencySummary LatencyRecorder::summary() const {
  std::vector<double> copy;
  LatencySummary s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    copy = samples_;
    s.count = count_;
    s.sum_ms = sum_ms_;
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < buckets_.size(); ++i) s.buckets[i] = cumulative += buckets_[i];
  }
  if (copy.empty()) return s;
  std::sort(copy.begin(), copy.end());
  // Nearest-rank percentiles.
  auto rank = [&copy](double p) {
    const auto n = static_cast<double>(copy.size());
    const auto k = static_cast<std::size_t>(std::ceil(p * n));
    return copy[std::min(copy.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.p50_ms = rank(0.50);
  s.p99_ms = rank(0.99);
  s.max_ms = copy.back();
  return s;
}

}  // namespace motl::daemon
