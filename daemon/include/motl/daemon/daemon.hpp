#pragma once
// motld's lifecycle (after chrony's main.c): start the modules in a fixed order, report
// readiness to systemd only once they all run, wait for SIGINT/SIGTERM on the main thread
// (signals are blocked in every thread and taken with sigtimedwait: no handler runs at all),
// log statistics periodically, then stop the modules in reverse order and log a final summary.

#include <optional>
#include <string>
#include <vector>

#include "motl/daemon/config.hpp"

namespace motl::daemon {

struct RunOptions {
  std::string version;
  // When set, written (atomically, key=value lines: pid, status_port, vlp16_port,
  // vlp16_position_port) once motld is ready, and removed at stop. For tests and scripts that
  // ask for port 0.
  std::optional<std::string> ready_file;
  // Where the configuration came from, read again on SIGHUP (README "Reload").
  std::optional<std::string> config_file;
  std::vector<std::string> overrides;
};

// What a SIGHUP does with a new configuration (README "Reload"): the keys applied while running
// (log.level, status.log_interval_s, labels.* but the mode, the learner's quotas, halting rule
// and SVM parameters, output.*) and those that need a restart (kept at their running values).
struct ReloadPlan {
  std::vector<std::string> applied;
  std::vector<std::string> need_restart;
};
ReloadPlan plan_reload(const DaemonConfig& running, const DaemonConfig& loaded);
// `running` with the live keys of `loaded`: what motld runs with after the reload.
DaemonConfig with_live_keys(const DaemonConfig& running, const DaemonConfig& loaded);

// Runs until SIGINT or SIGTERM; SIGHUP reloads the configuration (plan_reload). Returns the process exit code: 0 after a clean stop, 1 when a
// module cannot start (the reason is logged). Call from the main thread before any other thread
// exists (it blocks the stop signals for the threads it creates).
int run_daemon(const DaemonConfig& config, const RunOptions& options);

}  // namespace motl::daemon
