#pragma once
// The plugin's side of the simulator socket: connect, and read exactly n bytes with a deadline
// and a stop flag (polled every kPollMs, so a closing device never waits on a silent server).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

namespace motl_sim_openni {

inline constexpr int kPollMs = 50;

// A connected Unix stream socket to `path` (close-on-exec), or -1.
int connect_unix(const std::string& path);

enum class ReadResult : std::uint8_t { kOk, kClosed, kError, kTimeout, kStopped };

// Reads exactly `n` bytes into `out`. timeout_ms < 0 waits without a deadline (until data, EOF,
// an error or `stop`).
ReadResult read_exact(int fd, std::uint8_t* out, std::size_t n, int timeout_ms, const std::atomic<bool>& stop);

// True if `path` names a Unix socket (the simulator's device node).
bool socket_exists(const std::string& path);

}  // namespace motl_sim_openni
