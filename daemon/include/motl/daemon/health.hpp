#pragma once
// Whether motld is doing its job, from the counters of its stages (not only whether its threads
// iterate): over a sliding window each stage's input is compared with its output.
//
//   ok        every stage that gets input produces output
//   degraded  a sensor is silent (no VLP-16 data, no odometry while it is enabled): shown, not a
//             hang, so the watchdog is still fed
//   fault     a stage's input flows but it produces nothing (datagrams but no revolution,
//             revolutions but no detection frame, frames but none tracked, frames tracked but all
//             without a pose, odometry messages but every one refused): logged at each change, in
//             /status "health" and STATUS=
//
// A stalled thread (no heartbeat) is the daemon's watchdog check, not this one: the process is
// stuck and systemd should restart it. A fault here can have a cause a restart does not fix (a
// sensor of another product, odometry on another clock), so it does not withhold the watchdog.
//
// Pure; thread-compatible (the daemon's main thread owns it).

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace motl::daemon {

// Cumulative counters at one moment.
struct HealthSample {
  std::chrono::steady_clock::time_point at;
  std::uint64_t datagrams = 0;            // VLP-16 datagrams received
  std::uint64_t revolutions = 0;          // assembled
  std::uint64_t revolutions_processed = 0;  // by 3D detection
  std::uint64_t frames_tracked = 0;
  std::uint64_t frames_without_pose = 0;
  bool odometry_enabled = false;
  std::uint64_t odometry_received = 0;
  std::uint64_t odometry_refused = 0;     // malformed, truncated, off the timeline, implausible
  bool hokuyo_enabled = false;
  std::uint64_t hokuyo_scans = 0;         // decoded
  std::uint64_t leg_scans = 0;            // through the leg detector
  bool legs_enabled = false;              // a leg model is loaded
  bool xtion_enabled = false;
  std::uint64_t xtion_frames = 0;         // accepted from OpenNI2
  std::uint64_t depth_frames = 0;         // through the upper-body detector
  bool upper_body_enabled = false;        // a template is loaded
};

enum class HealthState { kOk, kDegraded, kFault };
const char* to_string(HealthState state);

struct HealthReport {
  HealthState state = HealthState::kOk;
  std::vector<std::string> problems;  // one line each, faults first; no counts, so equal while unchanged
  bool operator==(const HealthReport& o) const { return state == o.state && problems == o.problems; }
};

// A pipeline thread's latest iteration on the steady clock (steady_ns), for the watchdog: every
// thread of a running pipeline iterates at least every 200 ms, with or without data.
struct ThreadHeartbeat {
  const char* thread = "";  // its name (top -H, ps -L): motl-vlp16-rx, motl-detect3d, ...
  std::int64_t steady_ns = 0;
};
// The threads that have not iterated since `deadline_ns`, in the given order; empty when every
// one has.
std::vector<std::string> stalled_threads(const std::vector<ThreadHeartbeat>& heartbeats, std::int64_t deadline_ns);
// Those of `now` not in `before`, in `now`'s order (a thread that stalled, or one that recovered
// with the arguments swapped).
std::vector<std::string> threads_not_in(const std::vector<std::string>& now, const std::vector<std::string>& before);

class HealthMonitor {
 public:
  explicit HealthMonitor(std::chrono::milliseconds window = std::chrono::seconds(5)) : window_(window) {}

  // Adds a sample (at non-decreasing times) and judges the last `window`. Before a whole window
  // has passed since the first sample, the report is ok.
  HealthReport update(const HealthSample& sample);

 private:
  std::chrono::milliseconds window_;
  std::deque<HealthSample> samples_;
};

}  // namespace motl::daemon
