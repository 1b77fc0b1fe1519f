// GET /metrics of a running motld, read by a real Prometheus parser: Debian's
// python3-prometheus-client (tools/setup-debian.sh) under /usr/bin/python3, the interpreter its
// packages are installed for. The body must parse into typed families (no sample falls out of
// its family as "untyped"), with the families and values README "GET /metrics" promises.

#include <signal.h>

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace {

using namespace motl::test;

constexpr const char* kPython = "/usr/bin/python3";

// argv[1]: the /metrics body, argv[2]: vlp16.queue_capacity from /status. Exit 0 when it parses
// and holds what it should; otherwise the problems on stderr.
constexpr const char* kParserScript = R"(
import math, sys
from prometheus_client.parser import text_string_to_metric_families
with open(sys.argv[1]) as f:
    families = {m.name: m for m in text_string_to_metric_families(f.read())}
problems = []
# The parser keeps a counter's name without _total.
expected = {"motl_revolutions": "counter", "motl_vlp16_datagrams": "counter", "motl_vlp16_drops": "counter",
            "motl_queue_depth": "gauge", "motl_queue_capacity": "gauge", "motl_health_state": "gauge",
            "motl_uptime_seconds": "gauge", "motl_latency_seconds": "summary", "motl_tracks_live": "gauge",
            "motl_learner_samples": "counter", "motl_sensor_connected": "gauge",
            "motl_stage_duration_seconds": "histogram"}
for name, typ in expected.items():
    if name not in families:
        problems.append("missing " + name)
    elif families[name].type != typ:
        problems.append(name + " is " + families[name].type + ", not " + typ)
for m in families.values():
    if m.type == "untyped":
        problems.append("untyped family " + m.name)
    for s in m.samples:
        if not math.isfinite(s.value) or s.value < 0:
            problems.append("bad value %s %s %r" % (s.name, s.labels, s.value))
def value(name, **labels):
    for s in families[name].samples if name in families else []:
        if all(s.labels.get(k) == v for k, v in labels.items()):
            return s.value
    return None
if not (value("motl_uptime_seconds") or 0) > 0:
    problems.append("uptime not positive")
if value("motl_health_state") not in (0, 1, 2):
    problems.append("health state not 0, 1 or 2")
if value("motl_queue_capacity", queue="datagrams") != float(sys.argv[2]):
    problems.append("datagram queue capacity is not /status' %s" % sys.argv[2])
if value("motl_vlp16_drops", reason="queue_full") is None:
    problems.append("no queue_full drop reason")
# Each stage's histogram: cumulative buckets ending at +Inf = _count.
for stage in ("detection", "tracking"):
    samples = families["motl_stage_duration_seconds"].samples if "motl_stage_duration_seconds" in families else []
    buckets = [(float(s.labels["le"]), s.value) for s in samples
               if s.name.endswith("_bucket") and s.labels.get("stage") == stage]
    counts = [s.value for s in samples if s.name.endswith("_count") and s.labels.get("stage") == stage]
    if not buckets or not counts:
        problems.append("no histogram for stage " + stage)
        continue
    values = [v for _, v in sorted(buckets)]
    if values != sorted(values) or values[-1] != counts[0]:
        problems.append("histogram of %s not cumulative to its count: %r %r" % (stage, buckets, counts))
print("%d families" % len(families))
for p in problems:
    print(p, file=sys.stderr)
sys.exit(1 if problems else 0)
)";

TEST(MetricsParseTest, PrometheusClientParsesMotldsMetrics) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing (tools/setup-debian.sh installs it)";
  const fs::path dir = make_temp_dir("motl-metrics");
  ASSERT_FALSE(dir.empty());
  const fs::path ready = dir / "ready";
  const pid_t motld = spawn(motld_command(MOTLD_PATH, dir, ready), dir / "motld.out", dir / "motld.err");
  ASSERT_GT(motld, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(20))) << read_text(dir / "motld.err");
  const auto status_port = static_cast<std::uint16_t>(std::stoi(read_key_values(ready)["status_port"]));

  const std::string metrics = http_get(status_port, "/metrics");
  const long long capacity = json_number(http_get(status_port, "/status"), "queue_capacity");
  ::kill(motld, SIGTERM);
  const int stopped = wait_for(motld, std::chrono::seconds(30));
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir / "motld.err");
  ASSERT_NE(metrics.find("# TYPE motl_revolutions_total counter\n"), std::string::npos) << metrics;
  ASSERT_GT(capacity, 0);

  const fs::path body = dir / "metrics.txt";
  std::ofstream(body) << metrics;
  const pid_t python = spawn({kPython, "-c", kParserScript, body.string(), std::to_string(capacity)},
                             dir / "parser.out", dir / "parser.err");
  ASSERT_GT(python, 0);
  const int parsed = wait_for(python, std::chrono::seconds(60));
  EXPECT_TRUE(WIFEXITED(parsed) && WEXITSTATUS(parsed) == 0)
      << read_text(dir / "parser.err") << read_text(dir / "parser.out") << metrics;
  std::printf("prometheus_client: %s", read_text(dir / "parser.out").c_str());
  fs::remove_all(dir);
}

}  // namespace
