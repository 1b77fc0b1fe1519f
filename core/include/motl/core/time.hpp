#pragma once
// The one time type of the pipeline (ARCHITECTURE.md "Time"): nanoseconds as int64.
// Host times are CLOCK_REALTIME-based nanoseconds since the Unix epoch; every algorithm takes
// its time from data, never from a clock, so replays are deterministic.

#include <cstdint>

namespace motl {

using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;
inline constexpr TimeNs kNsPerHour = 3'600 * kNsPerS;

}  // namespace motl
