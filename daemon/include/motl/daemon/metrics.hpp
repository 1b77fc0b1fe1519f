#pragma once
// The body of GET /metrics (README "GET /metrics"): the counters of GET /status in the Prometheus
// text exposition format, version 0.0.4, built from the same snapshots. Names carry the `motl_`
// prefix and their unit; counters end in `_total`; latencies, kept in milliseconds by the
// pipelines, are exposed in seconds. Every family has one `# HELP` and one `# TYPE` line before
// its samples.
//
// Pure functions, thread-safe.

#include <string>
#include <string_view>

#include "motl/daemon/health.hpp"
#include "motl/daemon/perception_pipeline.hpp"
#include "motl/daemon/vlp16_pipeline.hpp"

namespace motl::daemon {

// The content type of the body below.
inline constexpr std::string_view kMetricsContentType = "text/plain; version=0.0.4; charset=utf-8";

// `uptime_s`: seconds since start (monotonic clock), as /status reports it.
std::string metrics_text(const Vlp16Snapshot& vlp16, const PerceptionSnapshot& perception, HealthState health,
                         double uptime_s);

// A label value as the format writes it between double quotes: backslash, double quote and
// line feed escaped as \\, \" and \n.
std::string escape_label_value(std::string_view value);

}  // namespace motl::daemon
