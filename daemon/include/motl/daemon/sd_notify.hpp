#pragma once
// The systemd notification protocol (sd_notify(3)) without libsystemd: one datagram to the
// AF_UNIX socket named by $NOTIFY_SOCKET ("@name" is an abstract socket). Outside systemd
// ($NOTIFY_SOCKET unset) every call is a no-op that returns false.
//
// Thread-safe: each call opens, sends and closes its own socket.

#include <chrono>
#include <optional>
#include <string>

namespace motl::daemon {

// Sends `state`, e.g. "READY=1\nSTATUS=listening". True when a datagram was sent.
bool sd_notify(const std::string& state);

// The watchdog period systemd expects ($WATCHDOG_USEC, honouring $WATCHDOG_PID), or nullopt when
// the watchdog is off. sd_watchdog_enabled(3) recommends pinging every half of it.
std::optional<std::chrono::microseconds> sd_watchdog_period();

}  // namespace motl::daemon
