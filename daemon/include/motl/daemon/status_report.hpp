#pragma once
// The daemon's counters as text: the /status JSON document, the periodic statistics line and the
// final summary. Pure functions of snapshots (README.md documents every field).

#include <cstdint>
#include <functional>
#include <string>

#include "motl/daemon/health.hpp"
#include "motl/daemon/status_server.hpp"
#include "motl/daemon/vlp16_pipeline.hpp"

namespace motl::daemon {

struct DaemonInfo {
  std::string version;
  std::uint16_t vlp16_port = 0;           // as bound
  std::uint16_t vlp16_position_port = 0;  // as bound, 0 = not listening
  std::uint16_t status_port = 0;          // as bound
  std::uint16_t odometry_port = 0;        // as bound, 0 = not listening
};

// Every datagram that did not become a decoded packet (kernel drops are separate: the kernel
// counts them before the daemon sees a datagram).
std::uint64_t total_drops(const Vlp16Snapshot& s);
// Every VLP-16 drop counter with its reason's name, in the order of GET /status's vlp16.drops
// (also GET /metrics' motl_vlp16_drops_total).
void for_each_vlp16_drop(const Vlp16Snapshot& s, const std::function<void(const char* reason, std::uint64_t n)>& emit);

// GET /status. `revolution_rate_hz` is measured by the caller over its last interval.
// `perception_json` and `health_json`, when not empty, are added as the "perception" and
// "health" objects.
std::string status_json(const DaemonInfo& info, double uptime_s, double revolution_rate_hz, const Vlp16Snapshot& s,
                        const std::string& perception_json = "", const std::string& health_json = "",
                        const std::string& status_server_json = "");

// {"connections":..,"requests":..,"refused":..,"timed_out":..,"accept_errors":..}
std::string status_server_json(const StatusServerStats& stats);

// {"state":"ok|degraded|fault","problems":[...]}
std::string health_json(const HealthReport& report);

// One line: totals, rates over the interval since `previous`, drops by reason.
std::string stats_line(const Vlp16Snapshot& current, const Vlp16Snapshot& previous, double interval_s);

// The short form for systemd's STATUS= (shown by `systemctl status`).
std::string status_text(const Vlp16Snapshot& current, const Vlp16Snapshot& previous, double interval_s);

}  // namespace motl::daemon
