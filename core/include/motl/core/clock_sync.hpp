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

// Estimates offset = host - sensor from (sensor, host) pairs, so that sensor + offset puts the
// data on the host timeline (ARCHITECTURE.md "Time").
//
// Transport delay only ever adds to the host time, so the target is the minimum over a sliding
// window of sensor time. The estimate moves towards that target by at most `max_slew_ppm` of the
// sensor time elapsed (both ways): it follows a real clock's drift (tens of ppm) but never bends
// the data's own intervals. That is what keeps a recording replayed at 10x real time at its
// recorded speeds: the host then sees the sensor clock run 10 times fast, the target offset falls
// by 0.9 s every second, and a plain minimum would stamp the data with the arrival pace. With the
// slew limit the stamps keep sensor-time intervals and run ahead of the host clock for as long as
// the replay lasts. Once the target lies more than `kFastSensorGapNs` below the estimate, the
// sensor runs ahead of the host faster than any clock drifts (200 ppm of a 10 s window is 2 ms): a
// replay faster than real time. The estimate then holds, so that the stamps keep the recording's
// intervals exactly; slewing on would compress them by max_slew_ppm, 1 s behind the recording's
// own schedule every 5,000 s of sensor time, which the odometry (stamped on that schedule) and
// every sensor that joins later would no longer meet. The price: a step of the host clock (an
// NTP step) forwards is absorbed only at the slew rate, and one back by more than a second not at
// all; a step of the *sensor* clock (reboot) is the driver's to detect, which then calls reset().
//
// The first sample may itself have come late (a handshake burst, a busy start): the estimate may
// fall towards a smaller target freely by up to `settle_ns` in all (transport-delay jitter, 50 ms
// by default) before the slew limit applies. At 10x that budget is spent within the first 55 ms
// of sensor time, so it bends nothing that matters.
class OffsetEstimator {
 public:
  static constexpr double kDefaultMaxSlewPpm = 200.0;
  static constexpr TimeNs kDefaultSettleNs = 50 * kNsPerMs;
  static constexpr TimeNs kFastSensorGapNs = 1 * kNsPerS;
  explicit OffsetEstimator(TimeNs window_ns = 10 * kNsPerS, double max_slew_ppm = kDefaultMaxSlewPpm,
                           TimeNs settle_ns = kDefaultSettleNs)
      : window_ns_(window_ns), max_slew_ppm_(max_slew_ppm), settle_ns_(settle_ns), settle_left_ns_(settle_ns) {}
  // Adds a pair and returns the current estimate.
  TimeNs update(TimeNs sensor_ns, TimeNs host_ns);
  std::optional<TimeNs> estimate() const;
  // The windowed minimum the estimate moves towards (host - sensor of the least-delayed sample).
  std::optional<TimeNs> target() const;
  void reset() {
    samples_.clear();
    estimate_.reset();
    settle_left_ns_ = settle_ns_;
  }

 private:
  struct Sample {
    TimeNs sensor_ns;
    TimeNs offset_ns;
  };
  TimeNs window_ns_;
  double max_slew_ppm_;
  TimeNs settle_ns_;
  TimeNs settle_left_ns_;  // of the free fall allowed after the first sample
  std::deque<Sample> samples_;  // monotonic queue: offsets increase from front to back
  std::optional<TimeNs> estimate_;
  TimeNs estimate_sensor_ns_ = 0;  // sensor time of the last update of estimate_
};

// How far the data's timeline runs ahead of the host clock, from the stamps one reference sensor
// (the VLP-16) gives its packets and the host times they arrived at. Live, the data keep pace with
// the host and the lead is about zero. In a replay at N times real time the stamps run N times
// fast (OffsetEstimator), and a sensor that connects mid-replay must join the data's timeline, not
// the host's: it adds the lead to its receive times.
//
// The data time "now" is each recent sample's stamp carried on at the data's rate against the host
// (measured over 0.1 s at first and after a silence of 5 s, provisionally from 10 ms on, then
// over intervals of at least 1 s; a silence keeps the rate measured before it until then), and of
// those the largest:
// the least-delayed packet, as OffsetEstimator takes the least-delayed sample. A packet sent or
// delivered late on a busy machine thus bends nothing; an underestimate would, since a joining
// sensor's own estimator keeps the earliest mapping it sees. Samples are kept for `window_ns` of
// host time, one per millisecond. The carrying on stops `max_extrapolation_ns` after the last
// packet's arrival plus how late the observing thread was then (its backlog: the packets that
// arrived meanwhile are still queued, not missing): a reference gone quiet stops advancing, and
// its lead decays as host time passes. Thread-compatible.
class DataTimeline {
 public:
  explicit DataTimeline(TimeNs window_ns = 200 * kNsPerMs, TimeNs max_extrapolation_ns = 100 * kNsPerMs)
      : window_ns_(window_ns), max_extrapolation_ns_(max_extrapolation_ns) {}
  // A packet stamped `stamp_ns` that arrived at `host_ns`, observed at host time `now_ns`.
  void observe(TimeNs stamp_ns, TimeNs host_ns, TimeNs now_ns);
  // The lead at host time `host_now_ns`, never negative (0 before the first sample).
  TimeNs lead_at(TimeNs host_now_ns) const;
  double rate() const { return rate_; }

 private:
  struct Sample {
    TimeNs stamp_ns;
    TimeNs host_ns;
  };
  TimeNs window_ns_;
  TimeNs max_extrapolation_ns_;
  std::deque<Sample> samples_;    // host time increasing, at most one per millisecond
  std::optional<Sample> anchor_;  // start of the current rate interval
  bool rate_measured_ = false;
  TimeNs backlog_ns_ = 0;  // now - arrival at the last observation
  double rate_ = 1.0;      // data time per host time
};

// Notices that the stamps of a stream that only rises (one sensor's revolutions or frames, in
// order) have started again further back: a stamp more than `step_ns` before the newest seen. A
// reference sensor's clock reset does that once motld has mapped it to the new timeline when the
// data ran ahead of the host clock (a recording replayed again at N times real time): the new
// pass starts at the host's time, the old one had reached host time + its lead. Live, a reset
// maps to the host clock both before and after, and nothing steps back (unless the host clock
// itself stepped back by more than `step_ns` before it). Thread-compatible.
class TimelineRestart {
 public:
  explicit TimelineRestart(TimeNs step_ns = kNsPerS) : step_ns_(step_ns) {}
  // True when `stamp_ns` begins a new timeline; either way it is the newest from now on.
  bool observe(TimeNs stamp_ns) {
    const bool restarted = newest_ && stamp_ns < *newest_ - step_ns_;
    if (!newest_ || stamp_ns > *newest_ || restarted) newest_ = stamp_ns;
    return restarted;
  }

 private:
  TimeNs step_ns_;
  std::optional<TimeNs> newest_;
};

// Places `us_past_hour` in the hour of `host_ns` that puts it closest to it (at most 30 minutes
// away): the top-of-hour ambiguity (ros velodyne resolveHourAmbiguity).
TimeNs resolve_hour(std::uint32_t us_past_hour, TimeNs host_ns);

}  // namespace motl
