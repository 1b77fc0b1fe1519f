#include "motl/daemon/health.hpp"

#include <algorithm>
#include <string>

namespace motl::daemon {

const char* to_string(HealthState state) {
  switch (state) {
    case HealthState::kOk: return "ok";
    case HealthState::kDegraded: return "degraded";
    case HealthState::kFault: return "fault";
  }
  return "unknown";
}

HealthReport HealthMonitor::update(const HealthSample& sample) {
  samples_.push_back(sample);
  // Keep the newest sample at least a window old as the baseline.
  while (samples_.size() > 2 && sample.at - samples_[1].at >= window_) samples_.pop_front();
  HealthReport report;
  const HealthSample& old = samples_.front();
  if (sample.at - old.at < window_) return report;
  // The texts carry no counts: a report changes only when a problem starts or ends (it is logged
  // at each change).
  const std::string in = " in the last " + std::to_string(window_.count() / 1000) + " s";

  std::vector<std::string> faults, degraded;
  const std::uint64_t datagrams = sample.datagrams - old.datagrams;
  const std::uint64_t revolutions = sample.revolutions - old.revolutions;
  const std::uint64_t processed = sample.revolutions_processed - old.revolutions_processed;
  const std::uint64_t tracked = sample.frames_tracked - old.frames_tracked;
  const std::uint64_t without_pose = sample.frames_without_pose - old.frames_without_pose;
  if (datagrams == 0) {
    degraded.push_back("vlp16: no data" + in + " (sensor absent, silent or on another port)");
  } else if (revolutions == 0) {
    faults.push_back("vlp16: datagrams but no revolution" + in + " (see vlp16.drops and vlp16.last_error)");
  }
  if (revolutions > 0 && processed == 0)
    faults.push_back("detection: revolutions but none processed" + in);
  if (processed > 0 && tracked == 0)
    faults.push_back("tracking: detection frames but none tracked" + in);
  if (tracked > 0 && without_pose == tracked)
    faults.push_back("tracking: every frame lacked an odometry pose" + in + " (see perception.odometry)");
  if (sample.odometry_enabled && sample.odometry_received == old.odometry_received) {
    if (sample.odometry_refused > old.odometry_refused) {
      faults.push_back("odometry: messages but every one refused" + in +
                       " (see perception.odometry: malformed, off the data timeline or implausible)");
    } else {
      degraded.push_back("odometry: no message accepted" + in);
    }
  }
  // The 3D loop goes on without the Hokuyo; the learning mode that uses it is then 3D-only.
  const std::uint64_t scans = sample.hokuyo_scans - old.hokuyo_scans;
  if (sample.hokuyo_enabled && scans == 0)
    degraded.push_back("hokuyo: no scan" + in + " (see perception.hokuyo.state and last_error)");
  if (sample.legs_enabled && scans > 0 && sample.leg_scans == old.leg_scans)
    faults.push_back("legs: scans but none through the leg detector" + in);
  // The same for the Xtion: the other sensors go on without it.
  const std::uint64_t depth = sample.xtion_frames - old.xtion_frames;
  if (sample.xtion_enabled && depth == 0)
    degraded.push_back("xtion: no depth frame" + in + " (see perception.xtion.state)");
  if (sample.upper_body_enabled && depth > 0 && sample.depth_frames == old.depth_frames)
    faults.push_back("upper_body: depth frames but none through the upper-body detector" + in);

  report.state = !faults.empty() ? HealthState::kFault : !degraded.empty() ? HealthState::kDegraded : HealthState::kOk;
  report.problems = std::move(faults);
  report.problems.insert(report.problems.end(), degraded.begin(), degraded.end());
  return report;
}

std::vector<std::string> stalled_threads(const std::vector<ThreadHeartbeat>& heartbeats, std::int64_t deadline_ns) {
  std::vector<std::string> stalled;
  for (const ThreadHeartbeat& h : heartbeats) {
    if (h.steady_ns <= deadline_ns) stalled.emplace_back(h.thread);
  }
  return stalled;
}

std::vector<std::string> threads_not_in(const std::vector<std::string>& now, const std::vector<std::string>& before) {
  std::vector<std::string> out;
  for (const std::string& t : now) {
    if (std::find(before.begin(), before.end(), t) == before.end()) out.push_back(t);
  }
  return out;
}

}  // namespace motl::daemon
