// GET /metrics' body (daemon/include/motl/daemon/metrics.hpp) on hand-filled snapshots: the
// shape of the Prometheus text format 0.0.4, the naming conventions, values and label escaping.

#include "motl/daemon/metrics.hpp"

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace motl::daemon {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

struct Filled {
  Vlp16Snapshot vlp16;
  PerceptionSnapshot perception;
  Filled() {
    vlp16.source.datagrams = 75400;
    vlp16.queue_full = 3;
    vlp16.queue_depth = 12;
    vlp16.queue_capacity = 4096;
    vlp16.stream.assembler.revolutions = 4321;
    vlp16.stream.errors[static_cast<std::size_t>(vlp16::DecodeError::kWrongSize)] = 7;
    perception.revolution_queue_capacity = 8;
    perception.detection_latency = {100, 12.5, 40.0, 55.0};
    perception.live_tracks = 2;
    perception.trajectories = 9;
    perception.learner.iteration = 3;
    perception.learner.positives_seen = 11;
    perception.learner.negatives_seen = 13;
    perception.xtion_enabled = true;
    perception.xtion = xtion::ClientStats{};
    perception.xtion->state = xtion::ClientState::kStreaming;
    perception.xtion->frames = 600;
  }
  std::string text() const { return metrics_text(vlp16, perception, HealthState::kDegraded, 12.25); }
};

// The metric name of a sample line, and of a family the samples may belong to (a summary's
// _count and _sum, a histogram's _bucket, _count and _sum belong to it).
std::string family_of(const std::string& sample_name, const std::set<std::string>& families) {
  for (const char* suffix : {"_count", "_sum", "_bucket"}) {
    const std::string s(suffix);
    if (sample_name.size() > s.size() && sample_name.compare(sample_name.size() - s.size(), s.size(), s) == 0) {
      const std::string base = sample_name.substr(0, sample_name.size() - s.size());
      if (families.count(base) != 0) return base;
    }
  }
  return sample_name;
}

TEST(MetricsTest, EveryLineIsACommentOrASample) {
  const std::regex comment(R"(# (HELP|TYPE) motl_[a-z0-9_]+ .+)");
  const std::regex sample(R"(motl_[a-z0-9_]+(\{[a-z_]+="([^"\\]|\\.)*"(,[a-z_]+="([^"\\]|\\.)*")*\})?( -?[0-9.e+-]+| NaN| [+-]Inf))");
  const auto lines = lines_of(Filled().text());
  ASSERT_GT(lines.size(), 20u);
  for (const std::string& line : lines)
    EXPECT_TRUE(std::regex_match(line, comment) || std::regex_match(line, sample)) << line;
}

TEST(MetricsTest, EachFamilyHasOneHelpAndOneTypeBeforeItsSamples) {
  std::map<std::string, int> help, type;
  std::map<std::string, std::string> types;
  std::set<std::string> families;
  for (const std::string& line : lines_of(Filled().text())) {
    std::istringstream words(line);
    std::string first, kind, name;
    words >> first;
    if (first == "#") {
      words >> kind >> name;
      (kind == "HELP" ? help : type)[name]++;
      if (kind == "TYPE") words >> types[name];
      families.insert(name);
      continue;
    }
    const std::string sample_name = first.substr(0, first.find('{'));
    const std::string family = family_of(sample_name, families);
    EXPECT_EQ(help[family], 1) << "sample before HELP: " << line;
    EXPECT_EQ(type[family], 1) << "sample before TYPE: " << line;
  }
  for (const auto& [name, count] : help) EXPECT_EQ(count, 1) << name;
  for (const auto& [name, count] : type) EXPECT_EQ(count, 1) << name;
  EXPECT_EQ(help.size(), type.size());
  for (const auto& [name, t] : types) {
    const bool total = name.size() > 6 && name.compare(name.size() - 6, 6, "_total") == 0;
    EXPECT_EQ(t == "counter", total) << name << " is a " << t;
  }
}

TEST(MetricsTest, ReportsTheSnapshotsValues) {
  const std::string text = Filled().text();
  EXPECT_NE(text.find("\nmotl_vlp16_datagrams_total 75400\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nmotl_revolutions_total 4321\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_vlp16_drops_total{reason=\"queue_full\"} 3\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_vlp16_drops_total{reason=\"wrong_size\"} 7\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_queue_depth{queue=\"datagrams\"} 12\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_queue_capacity{queue=\"revolutions\"} 8\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_health_state 1\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_uptime_seconds 12.25\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_sensor_connected{sensor=\"xtion\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_sensor_connected{sensor=\"hokuyo\"} 0\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_xtion_frames_total 600\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_tracks_live 2\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_trajectories_total 9\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_learner_iteration 3\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_learner_samples_total{label=\"negative\"} 13\n"), std::string::npos);
}

TEST(MetricsTest, ConvertsLatenciesFromMillisecondsToSeconds) {
  const std::string text = Filled().text();
  EXPECT_NE(text.find("\nmotl_latency_seconds{stage=\"detection\",quantile=\"0.5\"} 0.0125\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\nmotl_latency_seconds{stage=\"detection\",quantile=\"0.99\"} 0.04\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_latency_seconds_count{stage=\"detection\"} 100\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_latency_max_seconds{stage=\"detection\"} 0.055\n"), std::string::npos);
}

TEST(MetricsTest, StageTimesAreACumulativeHistogramInSeconds) {
  LatencyRecorder recorder;
  for (const double ms : {0.1, 0.3, 3.0, 3.0, 40.0, 5000.0}) recorder.record(ms);
  const LatencySummary l = recorder.summary();
  EXPECT_EQ(l.count, 6u);
  EXPECT_DOUBLE_EQ(l.sum_ms, 5046.4);
  EXPECT_EQ(l.buckets[0], 1u);                       // <= 0.25 ms
  EXPECT_EQ(l.buckets[1], 2u);                       // <= 0.5 ms
  EXPECT_EQ(l.buckets[4], 4u);                       // <= 5 ms
  EXPECT_EQ(l.buckets[7], 5u);                       // <= 50 ms
  EXPECT_EQ(l.buckets[kLatencyBucketsMs.size() - 1], 5u);  // <= 1 s: not the 5 s one
  PerceptionSnapshot p;
  p.detection_latency = l;
  const std::string text = metrics_text(Vlp16Snapshot{}, p, HealthState::kOk, 1.0);
  EXPECT_NE(text.find("# TYPE motl_stage_duration_seconds histogram\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nmotl_stage_duration_seconds_bucket{stage=\"detection\",le=\"0.00025\"} 1\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\nmotl_stage_duration_seconds_bucket{stage=\"detection\",le=\"0.05\"} 5\n"), std::string::npos);
  EXPECT_NE(text.find("\nmotl_stage_duration_seconds_bucket{stage=\"detection\",le=\"+Inf\"} 6\n"), std::string::npos);
  const std::string sum_line = "\nmotl_stage_duration_seconds_sum{stage=\"detection\"} ";
  ASSERT_NE(text.find(sum_line), std::string::npos);
  EXPECT_NEAR(std::stod(text.substr(text.find(sum_line) + sum_line.size())), 5.0464, 1e-9);  // 5046.4 ms
  EXPECT_NE(text.find("\nmotl_stage_duration_seconds_count{stage=\"detection\"} 6\n"), std::string::npos);
}

TEST(MetricsTest, EscapesBackslashQuoteAndNewlineInLabelValues) {
  EXPECT_EQ(escape_label_value("plain"), "plain");
  EXPECT_EQ(escape_label_value("a\\b"), "a\\\\b");
  EXPECT_EQ(escape_label_value("say \"hi\""), "say \\\"hi\\\"");
  EXPECT_EQ(escape_label_value("two\nlines"), "two\\nlines");
}

TEST(MetricsTest, EmptySnapshotsGiveZeroesNotGaps) {
  const std::string text = metrics_text({}, {}, HealthState::kOk, 0.0);
  EXPECT_NE(text.find("\nmotl_hokuyo_scans_total 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nmotl_xtion_refused_frames_total{reason="), std::string::npos);
  EXPECT_NE(text.find("\nmotl_health_state 0\n"), std::string::npos);
}

}  // namespace
}  // namespace motl::daemon
