#include "motl/core/clock_sync.hpp"

#include <algorithm>

namespace motl {

std::int64_t CounterUnwrapper::unwrap(std::int64_t counter) {
  if (last_ && counter < *last_ - modulus_ / 2) ++wraps_;
  // A reordered value from just before a wrap arrives after it: keep it in the previous turn.
  if (last_ && counter > *last_ + modulus_ / 2 && wraps_ > 0) return counter + (wraps_ - 1) * modulus_;
  last_ = counter;
  return counter + wraps_ * modulus_;
}

TimeNs OffsetEstimator::update(TimeNs sensor_ns, TimeNs host_ns) {
  const TimeNs offset = host_ns - sensor_ns;
  // Monotonic queue of the window's minimum: a new sample makes every larger one irrelevant.
  while (!samples_.empty() && samples_.back().offset_ns >= offset) samples_.pop_back();
  samples_.push_back({sensor_ns, offset});
  while (samples_.front().sensor_ns < sensor_ns - window_ns_) samples_.pop_front();
  const TimeNs target = samples_.front().offset_ns;
  if (!estimate_) {
    estimate_ = target;
    estimate_sensor_ns_ = sensor_ns;
    return *estimate_;
  }
  // A reordered sample (older sensor time) moves nothing: no time has passed on the sensor.
  if (sensor_ns <= estimate_sensor_ns_) return *estimate_;
  const double elapsed_ns = static_cast<double>(sensor_ns - estimate_sensor_ns_);
  const auto max_step = static_cast<TimeNs>(elapsed_ns * max_slew_ppm_ * 1e-6);
  // Falling beyond the slew spends the settling budget first (a late first sample).
  const TimeNs free_fall = std::clamp(*estimate_ - max_step - target, TimeNs{0}, settle_left_ns_);
  settle_left_ns_ -= free_fall;
  estimate_ = std::clamp(target, *estimate_ - max_step - free_fall, *estimate_ + max_step);
  estimate_sensor_ns_ = sensor_ns;
  return *estimate_;
}

std::optional<TimeNs> OffsetEstimator::estimate() const { return estimate_; }

std::optional<TimeNs> OffsetEstimator::target() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.front().offset_ns;
}

TimeNs resolve_hour(std::uint32_t us_past_hour, TimeNs host_ns) {
  const TimeNs hour_start = host_ns - ((host_ns % kNsPerHour) + kNsPerHour) % kNsPerHour;
  TimeNs t = hour_start + static_cast<TimeNs>(us_past_hour) * kNsPerUs;
  if (t - host_ns > kNsPerHour / 2) t -= kNsPerHour;
  if (host_ns - t > kNsPerHour / 2) t += kNsPerHour;
  return t;
}

}  // namespace motl
