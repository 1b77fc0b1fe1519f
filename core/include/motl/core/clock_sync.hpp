#pragma once
// Mapping a sensor's clock onto host time (ARCHITECTURE.md "Time"). Pure and thread-compatible.

#include <cstdint>
#include <deque>
#include <optional>

#include "motl/core/time.hpp"

namespace motl {

// Extends a wrapping counter (VLP-16 µs past the hour, Hokuyo 24-bit ms) to a monotonic int64.
// A step backwards by more than half the modulus counts as one wrap; smaller steps backwards
// (reordered packets) are returned as they are, without a wrap.
class CounterUnwrapper {
 public:
  explicit CounterUnwrapper(std::int64_t modulus) : modulus_(modulus) {}
  std::int64_t unwrap(std::int64_t counter);
  void reset() { last_.reset(); wraps_ = 0; }

 private:
  std::int64_t modulus_;
  std::optional<std::int64_t> last_;
  std::int64_t wraps_ = 0;
};

// Estimates offset = host - sensor from (sensor, host) pairs. Transport delay only ever adds to
// the host time, so the estimate is the minimum over a sliding window; the window lets it follow
// drift between the two clocks.
class OffsetEstimator {
 public:
  explicit OffsetEstimator(TimeNs window_ns = 10 * kNsPerS) : window_ns_(window_ns) {}
  // Adds a pair and returns the current estimate.
  TimeNs update(TimeNs sensor_ns, TimeNs host_ns);
  std::optional<TimeNs> estimate() const;
  void reset() { samples_.clear(); }

 private:
  struct Sample {
    TimeNs sensor_ns;
    TimeNs offset_ns;
  };
  TimeNs window_ns_;
  std::deque<Sample> samples_;  // monotonic queue: offsets increase from front to back
};

// Places `us_past_hour` in the hour of `host_ns` that puts it closest to it (at most 30 minutes
// away): the top-of-hour ambiguity (ros velodyne resolveHourAmbiguity).
TimeNs resolve_hour(std::uint32_t us_past_hour, TimeNs host_ns);

}  // namespace motl
