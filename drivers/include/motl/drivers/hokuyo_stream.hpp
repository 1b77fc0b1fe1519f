#pragma once
// The whole Hokuyo UTM-30LX receive path after the transport: bytes -> SCIP reply parser ->
// 24-bit clock -> host timeline -> motl::LaserScan. The live client (hokuyo_client.hpp) and
// recordings feed it the same way: (bytes, host receive time), in any chunks. No I/O.
// Owned by one thread (thread-compatible).
//
// Time of a scan (ARCHITECTURE.md "Time"). A scan's 24-bit millisecond stamp refers to the rear
// of the sweep: the UTM-30LX's mirror turns counter-clockwise seen from above (the step angle
// grows with the step) and its timestamps start from the rear centre of the device (as urg_node
// states). A step s is therefore measured ((s − AFRT)/ARES + 1/2) · scan period after the stamp:
// step 0 (−135°) 3.125 ms after it, the front step 12.5 ms, step 1080 (+135°) 21.875 ms, at
// 25 ms a sweep. The stamp is unwrapped (TimestampUnwrapper: the counter wraps every 4.66 h) and
// mapped onto the host timeline with an OffsetEstimator. The estimator is given the sensor time
// at which the reply's last value was measured, the earliest the reply can leave the sensor,
// paired with the host time the reply was complete; transport delay only ever adds to that
// difference, so the estimate is the smallest one seen (OffsetEstimator's contract).
//
// Clock steps: a sensor that reboots (a USB replug powers it up again) restarts its counter near
// 0, and a recording replayed a second time steps back by its length. As vlp16::Stream does,
// each scan's sensor time is compared with the timeline: a scan more than
// `clock_step_tolerance_ns` behind the previous scan, or ahead of the previous scan's sensor time
// plus the host time elapsed since, is dropped and counted `off_timeline`. When
// `clock_reset_scans` consecutive scans agree on a new timeline (one corrupt stamp never resets
// anything), the unwrapper and the estimator start afresh from that scan (`clock_resets`).
// A scan behind the prediction but not behind its predecessor is a late delivery (a stalled
// link, then a burst) or a replay faster than real time: the timeline holds.
//
// Geometry comes from the last valid PP reply seen (ARES, AFRT, DMIN, DMAX, SCAN), else from the
// UTM-30LX constants (scip::utm30lx). With a cluster count c > 1, value j stands for the steps
// start + j·c ... start + j·c + c − 1 (the sensor sends their minimum); its angle and time are
// those of the middle of that group.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "motl/core/clock_sync.hpp"
#include "motl/core/laser_scan.hpp"
#include "motl/core/time.hpp"
#include "motl/drivers/scip_codec.hpp"

namespace motl::hokuyo {

struct StreamOptions {
  TimeNs clock_window_ns = 10 * kNsPerS;          // OffsetEstimator window
  TimeNs clock_step_tolerance_ns = 1 * kNsPerS;   // deviation from the timeline that is a step
  std::uint32_t clock_reset_scans = 10;           // consecutive scans on a new timeline (0.25 s)
};

struct StreamCounters {
  std::uint64_t bytes = 0;
  std::uint64_t scans = 0;              // LaserScans produced
  std::uint64_t other_replies = 0;      // non-scan replies: statuses, VV, PP, II, TM1, GD, ...
  std::uint64_t scan_errors = 0;        // MD/MS/ME answered with an error status (see last_error)
  std::uint64_t bad_parameters = 0;     // PP replies with inconsistent values, not used
  std::uint64_t off_timeline = 0;       // scans dropped while a clock step is confirmed
  std::uint64_t clock_resets = 0;       // new timelines adopted (sensor reboot, replay restart)
  std::uint64_t truncated_replies = 0;  // a reply cut off by reset_connection()
  std::uint64_t skipped_lines = 0;      // lines the parser dropped while resynchronising
  std::array<std::uint64_t, scip::kDecodeErrorCount> parser_errors{};  // by scip::DecodeError
  std::uint64_t parser_drops() const;   // sum of parser_errors
  // Replies lost: parser errors, off-timeline scans and truncated replies.
  std::uint64_t drops() const { return parser_drops() + off_timeline + truncated_replies; }
};

class Stream {
 public:
  explicit Stream(StreamOptions options = {});

  // Consumes `bytes`, all received at `host_ns` (CLOCK_REALTIME ns). Every scan the bytes
  // complete is appended to `scans`; every other complete reply (the handshake's statuses, VV,
  // PP, II, TM1) to `replies` when it is given. A PP reply also sets the geometry.
  void add(std::string_view bytes, TimeNs host_ns, std::vector<LaserScan>& scans,
           std::vector<scip::Reply>* replies = nullptr);

  // The connection was closed and a new one opens: a partial reply is discarded (counted
  // `truncated_replies` when bytes of it had arrived). The timeline is kept: a reconnect to the
  // same sensor continues it, a rebooted sensor is found as a clock step.
  void reset_connection();

  const StreamCounters& counters() const;
  // The PP reply the geometry comes from; nullopt before one was seen.
  const std::optional<scip::SensorParameters>& parameters() const { return parameters_; }
  // The most recent refusal in words: a decode error, an error status, a clock step.
  const std::string& last_error() const { return last_error_; }

 private:
  void on_reply(const scip::Reply& reply, TimeNs host_ns, std::vector<LaserScan>& scans,
                std::vector<scip::Reply>* replies);
  // Sensor time of the scan on the current timeline; false when it is off the timeline.
  bool place_on_timeline(std::uint32_t counter_ms, TimeNs host_ns, TimeNs& sensor_ns);
  void to_laser_scan(const scip::ScanData& data, TimeNs stamp_ns, LaserScan& out) const;
  TimeNs step_time_ns(double step) const;  // after the stamp
  void reset_timeline();

  StreamOptions options_;
  scip::ReplyParser parser_;
  scip::Reply reply_;
  scip::TimestampUnwrapper unwrapper_;
  OffsetEstimator offset_;
  std::optional<scip::SensorParameters> parameters_;
  scip::SensorParameters geometry_;  // parameters_ or the UTM-30LX constants
  mutable StreamCounters counters_;
  std::uint64_t parser_errors_seen_ = 0;
  bool partial_reply_ = false;  // bytes after the last complete reply
  std::uint64_t sequence_ = 0;

  std::optional<TimeNs> last_sensor_ns_;  // of the last scan on the timeline
  TimeNs last_host_ns_ = 0;
  std::optional<TimeNs> candidate_offset_ns_;  // host − sensor of the new timeline being confirmed
  std::uint32_t candidate_scans_ = 0;
  std::string last_error_;
};

}  // namespace motl::hokuyo
