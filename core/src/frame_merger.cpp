#include "motl/core/frame_merger.hpp"

#include <utility>

namespace motl {

FrameMerger::FrameMerger(FrameMergerOptions options) : options_(options) {}

bool FrameMerger::add(DetectionFrame frame) {
  const auto d = static_cast<std::size_t>(frame.detector);
  if (d >= kDetectorCount) return false;
  if (released_any_ && frame.stamp_ns < last_released_ns_) {
    ++counters_.late[d];
    return false;
  }
  // A detector's own frames come in order; one that steps back (a clock reset upstream) is
  // queued behind its predecessors, and is late if one of them was released after it.
  ++counters_.added[d];
  if (!newest_any_) {
    // Expected detectors start out as if they had just sent a frame before this one.
    for (std::size_t k = 0; k < kDetectorCount; ++k) {
      if (options_.expected[k] && k != d) newest_[k] = frame.stamp_ns - 1;
    }
  }
  if (!newest_[d] || frame.stamp_ns > *newest_[d]) newest_[d] = frame.stamp_ns;
  if (!newest_any_ || frame.stamp_ns > *newest_any_) newest_any_ = frame.stamp_ns;
  queues_[d].push_back(std::move(frame));
  return true;
}

void FrameMerger::drop_late_fronts() {
  if (!released_any_) return;
  for (std::size_t d = 0; d < kDetectorCount; ++d) {
    while (!queues_[d].empty() && queues_[d].front().stamp_ns < last_released_ns_) {
      queues_[d].pop_front();
      ++counters_.late[d];
    }
  }
}

int FrameMerger::oldest() const {
  int best = -1;
  for (std::size_t d = 0; d < kDetectorCount; ++d) {
    if (queues_[d].empty()) continue;
    if (best < 0 || queues_[d].front().stamp_ns < queues_[static_cast<std::size_t>(best)].front().stamp_ns) {
      best = static_cast<int>(d);
    }
  }
  return best;
}

DetectionFrame FrameMerger::take(int detector) {
  auto& q = queues_[static_cast<std::size_t>(detector)];
  DetectionFrame frame = std::move(q.front());
  q.pop_front();
  if (!released_any_ || frame.stamp_ns > last_released_ns_) last_released_ns_ = frame.stamp_ns;
  released_any_ = true;
  ++counters_.released;
  return frame;
}

std::optional<DetectionFrame> FrameMerger::pop() {
  drop_late_fronts();
  const int d = oldest();
  if (d < 0) return std::nullopt;
  const TimeNs stamp = queues_[static_cast<std::size_t>(d)].front().stamp_ns;
  for (std::size_t k = 0; k < kDetectorCount; ++k) {
    if (queues_[k].size() > options_.max_queued_per_detector) {
      ++counters_.overflow[k];
      return take(d);
    }
  }
  if (*newest_any_ - stamp > options_.reorder_window_ns) return take(d);
  for (std::size_t k = 0; k < kDetectorCount; ++k) {
    if (static_cast<int>(k) == d || !newest_[k]) continue;       // never seen: holds nothing back
    if (*newest_any_ - *newest_[k] > options_.idle_after_ns) continue;  // gone quiet
    if (*newest_[k] < stamp) return std::nullopt;  // may still send a frame before this one
  }
  return take(d);
}

std::optional<DetectionFrame> FrameMerger::pop_any() {
  drop_late_fronts();
  const int d = oldest();
  if (d < 0) return std::nullopt;
  return take(d);
}

std::size_t FrameMerger::queued() const {
  std::size_t n = 0;
  for (const auto& q : queues_) n += q.size();
  return n;
}

void FrameMerger::restart_timeline() {
  for (auto& q : queues_) q.clear();
  newest_.fill(std::nullopt);
  newest_any_.reset();
  last_released_ns_ = 0;
  released_any_ = false;
}

}  // namespace motl
