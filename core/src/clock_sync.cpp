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
  // A sensor clock far ahead of the host's: a faster replay, whose intervals stay exact.
  if (*estimate_ - target > kFastSensorGapNs) {
    estimate_sensor_ns_ = sensor_ns;
    return *estimate_;
  }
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

void DataTimeline::observe(TimeNs stamp_ns, TimeNs host_ns, TimeNs now_ns) {
  // A rate interval longer than this spans a silence (or a new timeline): start a new one and
  // keep the rate measured before it until the next is measured.
  constexpr TimeNs kMaxRateIntervalNs = 5 * kNsPerS;
  constexpr TimeNs kProvisionalRateIntervalNs = 10 * kNsPerMs;
  constexpr TimeNs kFirstRateIntervalNs = 100 * kNsPerMs, kRateIntervalNs = 1 * kNsPerS;
  constexpr TimeNs kBucketNs = 1 * kNsPerMs;
  constexpr double kMinRate = 0.01, kMaxRate = 1000.0;
  const Sample sample{stamp_ns, host_ns};
  if (!samples_.empty() && (host_ns < samples_.back().host_ns || host_ns - samples_.back().host_ns > kMaxRateIntervalNs)) {
    samples_.clear();
    anchor_.reset();
    rate_measured_ = false;  // measured again soon: a restarted replay may run at another speed
  }
  backlog_ns_ = std::max<TimeNs>(0, now_ns - host_ns);
  // One sample per bucket of arrival time: of those that arrived together (a burst from a sender
  // that fell behind), the newest stamp is the least delayed.
  if (!samples_.empty() && host_ns / kBucketNs == samples_.back().host_ns / kBucketNs) {
    const Sample& back = samples_.back();
    if (static_cast<double>(stamp_ns - back.stamp_ns) > rate_ * static_cast<double>(host_ns - back.host_ns))
      samples_.back() = sample;
    return;
  }
  samples_.push_back(sample);
  while (samples_.size() > 1 && samples_.back().host_ns - samples_.front().host_ns > window_ns_) samples_.pop_front();
  if (samples_.size() < 2) return;
  // A bucket has closed: the rate from the first closed bucket of the interval to this one.
  const Sample closed = samples_[samples_.size() - 2];
  if (!anchor_ || anchor_->host_ns > closed.host_ns) {
    anchor_ = closed;
    return;
  }
  const TimeNs span = closed.host_ns - anchor_->host_ns;
  const bool complete = span >= (rate_measured_ ? kRateIntervalNs : kFirstRateIntervalNs);
  if (!complete && (rate_measured_ || span < kProvisionalRateIntervalNs)) return;
  const double rate = static_cast<double>(closed.stamp_ns - anchor_->stamp_ns) / static_cast<double>(span);
  if (rate < kMinRate || rate > kMaxRate) return;
  rate_ = rate;
  if (complete) {
    rate_measured_ = true;
    anchor_ = closed;
  }
}

TimeNs DataTimeline::lead_at(TimeNs host_now_ns) const {
  if (samples_.empty()) return 0;
  // Carried on no further than the last arrival + the observer's backlog + the bound.
  const TimeNs until = std::min(host_now_ns, samples_.back().host_ns + backlog_ns_ + max_extrapolation_ns_);
  TimeNs data_now = samples_.back().stamp_ns;
  for (const Sample& s : samples_) {
    const TimeNs since = std::max<TimeNs>(0, until - s.host_ns);
    data_now = std::max(data_now, s.stamp_ns + static_cast<TimeNs>(rate_ * static_cast<double>(since)));
  }
  return std::max<TimeNs>(0, data_now - host_now_ns);
}

TimeNs resolve_hour(std::uint32_t us_past_hour, TimeNs host_ns) {
  const TimeNs hour_start = host_ns - ((host_ns % kNsPerHour) + kNsPerHour) % kNsPerHour;
  TimeNs t = hour_start + static_cast<TimeNs>(us_past_hour) * kNsPerUs;
  if (t - host_ns > kNsPerHour / 2) t -= kNsPerHour;
  if (host_ns - t > kNsPerHour / 2) t += kNsPerHour;
  return t;
}

}  // namespace motl
