// hokuyo::Stream: SCIP bytes + host receive times -> LaserScans. Per-step time across the sweep,
// geometry from PP, error codes, the 24-bit wrap, sensor reboots, fast replays and garbage.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "motl/drivers/hokuyo_stream.hpp"
#include "motl/drivers/scip_encoder.hpp"

namespace motl::hokuyo {
namespace {

constexpr TimeNs kHostBaseNs = 1'700'000'000 * kNsPerS;  // a CLOCK_REALTIME-like epoch time
constexpr TimeNs kSweepNs = 25 * kNsPerMs;
constexpr double kPi = 3.14159265358979323846;
// Step 1080 is measured 21.875 ms after the stamp: the earliest a full scan can be sent.
constexpr TimeNs kLastStepNs = 21'875'000;

const scip::ScanRequest kFullMd{scip::ScanType::kMd, 0, 1080, 1, 0, 0};

std::vector<std::uint32_t> distances(std::size_t n, std::uint32_t seed) {
  std::vector<std::uint32_t> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = 100 + static_cast<std::uint32_t>((i * 37 + seed) % 29000);
  return d;
}

std::string scan_bytes(const scip::ScanRequest& request, std::uint32_t stamp_ms,
                       const std::vector<std::uint32_t>& d, const std::vector<std::uint32_t>& intensity = {}) {
  std::string out;
  EXPECT_TRUE(scip::append_scan_reply(request, "", stamp_ms, d, intensity, out));
  return out;
}
std::string full_scan(std::uint32_t stamp_ms) { return scan_bytes(kFullMd, stamp_ms, distances(1081, stamp_ms)); }

// Feeds `count` full scans, stamp k·25 ms from `first_stamp_ms`, each received at
// host_of(k) (host time of the complete reply).
template <typename HostOf>
std::vector<LaserScan> feed(Stream& stream, std::uint32_t first_stamp_ms, int count, HostOf host_of) {
  std::vector<LaserScan> scans;
  for (int k = 0; k < count; ++k) {
    const std::uint32_t stamp = static_cast<std::uint32_t>((first_stamp_ms + 25u * k) & 0xFFFFFF);
    stream.add(full_scan(stamp), host_of(k), scans);
  }
  return scans;
}

TEST(HokuyoStreamTest, PerStepTimesStartAtTheRearOfTheSweep) {
  Stream stream;
  std::vector<LaserScan> scans;
  // Received exactly when the last step was measured (no transport delay): host = sensor time.
  const std::uint32_t stamp_ms = 5000;
  const TimeNs stamp_host_ns = kHostBaseNs;
  stream.add(full_scan(stamp_ms), stamp_host_ns + kLastStepNs, scans);
  // A later scan arriving 7 ms late does not move the mapping (transport delay only adds).
  stream.add(full_scan(stamp_ms + 25), stamp_host_ns + kSweepNs + kLastStepNs + 7 * kNsPerMs, scans);
  ASSERT_EQ(scans.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const LaserScan& s = scans[k];
    const TimeNs stamp_k = stamp_host_ns + static_cast<TimeNs>(k) * kSweepNs;
    ASSERT_EQ(s.range_m.size(), 1081u);
    EXPECT_EQ(s.first_step_ns - stamp_k, 3'125'000);  // (−135° + 180°)/360° · 25 ms
    EXPECT_EQ(s.step_period_ns, 17'361);              // 25 ms / 1440
    EXPECT_NEAR(static_cast<double>(s.stamp_ns() - stamp_k), 12.5e6, 200.0);  // front step
    const TimeNs last_ns = s.first_step_ns + 1080 * s.step_period_ns;
    EXPECT_NEAR(static_cast<double>(last_ns - stamp_k), 21.875e6, 200.0);
    EXPECT_NEAR(s.first_angle_rad, -0.75 * kPi, 1e-12);
    EXPECT_NEAR(s.angle_rad(540), 0.0, 1e-12);
    EXPECT_NEAR(s.angle_increment_rad, 2 * kPi / 1440, 1e-15);
    EXPECT_EQ(s.sequence, k);
  }
}

TEST(HokuyoStreamTest, ClusterAndStepRangeSetTimesAndAnglesOfEachValue) {
  Stream stream;
  std::vector<LaserScan> scans;
  const scip::ScanRequest request{scip::ScanType::kMd, 540, 1080, 3, 0, 0};  // 181 values
  stream.add(scan_bytes(request, 0, distances(181, 1)), kHostBaseNs + kLastStepNs, scans);
  ASSERT_EQ(scans.size(), 1u);
  const LaserScan& s = scans[0];
  ASSERT_EQ(s.range_m.size(), 181u);
  // Value 0 stands for steps 540..542: its middle, step 541.
  EXPECT_NEAR(s.first_angle_rad, 2 * kPi / 1440, 1e-12);
  EXPECT_NEAR(s.angle_increment_rad, 3 * 2 * kPi / 1440, 1e-12);
  EXPECT_NEAR(static_cast<double>(s.first_step_ns - kHostBaseNs), 12.5e6 + 25e6 / 1440, 1.0);
  EXPECT_EQ(s.step_period_ns, 52'083);
}

TEST(HokuyoStreamTest, RangesInMetresErrorCodesKeptIntensitiesForMe) {
  Stream stream;
  std::vector<LaserScan> scans;
  std::vector<std::uint32_t> d(1081, 1500);
  d[0] = 0;
  d[10] = 22;
  d[11] = 23;
  d[1080] = 60000;
  d[1079] = 60001;  // beyond DMAX: no sensor sends it (found by fuzz_hokuyo_stream)
  std::vector<std::uint32_t> intensity(1081);
  for (std::size_t i = 0; i < intensity.size(); ++i) intensity[i] = static_cast<std::uint32_t>(i * 11);
  const scip::ScanRequest me{scip::ScanType::kMe, 0, 1080, 1, 0, 0};
  stream.add(scan_bytes(me, 0, d, intensity), kHostBaseNs, scans);
  ASSERT_EQ(scans.size(), 1u);
  const LaserScan& s = scans[0];
  EXPECT_TRUE(std::isnan(s.range_m[0]));
  EXPECT_TRUE(std::isnan(s.range_m[10]));
  EXPECT_FLOAT_EQ(s.range_m[11], 0.023f);
  EXPECT_FLOAT_EQ(s.range_m[5], 1.5f);
  EXPECT_FLOAT_EQ(s.range_m[1080], 60.0f);
  ASSERT_EQ(s.error_code.size(), 1081u);
  EXPECT_EQ(s.error_code[0], 0u);
  EXPECT_EQ(s.error_code[10], 22u);
  EXPECT_TRUE(std::isnan(s.range_m[1079]));
  EXPECT_EQ(s.error_code[1079], kBeyondMaxRangeCode);
  EXPECT_EQ(s.error_code[1080], 0u);
  ASSERT_EQ(s.intensity.size(), 1081u);
  EXPECT_FLOAT_EQ(s.intensity[100], 1100.0f);
  EXPECT_FLOAT_EQ(s.min_range_m, 0.023f);
  EXPECT_FLOAT_EQ(s.max_range_m, 60.0f);

  // MD: no intensities; no error codes when every value is a range.
  stream.add(full_scan(25), kHostBaseNs + kSweepNs, scans);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_TRUE(scans[1].intensity.empty());
  EXPECT_TRUE(scans[1].error_code.empty());
}

TEST(HokuyoStreamTest, GeometryFollowsThePpReply) {
  // A URG-04LX-like sensor: 1024 steps a turn, front at 384, 600 rpm, DMIN 20.
  scip::SensorParameters p = scip::utm30lx::parameters();
  p.model = "URG-04LX";
  p.steps_per_turn = 1024;
  p.first_step = 44;
  p.last_step = 725;
  p.front_step = 384;
  p.scan_rpm = 600;
  p.min_distance_mm = 20;
  p.max_distance_mm = 5600;
  std::string bytes;
  scip::append_parameters_reply("PP", p, bytes);
  const scip::ScanRequest request{scip::ScanType::kMd, 44, 725, 1, 0, 0};
  std::vector<std::uint32_t> d(682, 21);
  bytes += scan_bytes(request, 0, d);
  Stream stream;
  std::vector<LaserScan> scans;
  std::vector<scip::Reply> replies;
  stream.add(bytes, kHostBaseNs, scans, &replies);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].kind, scip::ReplyKind::kParameters);
  ASSERT_TRUE(stream.parameters());
  EXPECT_EQ(stream.parameters()->model, "URG-04LX");
  ASSERT_EQ(scans.size(), 1u);
  const LaserScan& s = scans[0];
  EXPECT_NEAR(s.first_angle_rad, (44.0 - 384.0) * 2 * kPi / 1024, 1e-12);
  EXPECT_EQ(s.step_period_ns, 97'656);  // 100 ms / 1024
  EXPECT_FALSE(std::isnan(s.range_m[0]));  // 21 mm is a range for DMIN 20
  EXPECT_FLOAT_EQ(s.max_range_m, 5.6f);
  EXPECT_EQ(stream.counters().other_replies, 1u);
}

TEST(HokuyoStreamTest, InconsistentPpIsCountedAndNotUsed) {
  scip::SensorParameters p = scip::utm30lx::parameters();
  p.scan_rpm = 0;
  std::string bytes;
  scip::append_parameters_reply("PP", p, bytes);
  Stream stream;
  std::vector<LaserScan> scans;
  stream.add(bytes + full_scan(0), kHostBaseNs, scans);
  EXPECT_FALSE(stream.parameters());
  EXPECT_EQ(stream.counters().bad_parameters, 1u);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].step_period_ns, 17'361);
}

TEST(HokuyoStreamTest, UnwrapsThe24BitCounterAfter4Point66Hours) {
  Stream stream;
  const std::uint32_t first = (1u << 24) - 40 * 25;  // one second before the wrap
  const std::vector<LaserScan> scans =
      feed(stream, first, 200, [](int k) { return kHostBaseNs + k * kSweepNs + kLastStepNs + 1000; });
  ASSERT_EQ(scans.size(), 200u);
  for (std::size_t k = 1; k < scans.size(); ++k) {
    EXPECT_EQ(scans[k].first_step_ns - scans[k - 1].first_step_ns, kSweepNs) << k;
  }
  EXPECT_EQ(stream.counters().clock_resets, 0u);
  EXPECT_EQ(stream.counters().off_timeline, 0u);
}

TEST(HokuyoStreamTest, SensorRebootIsDetectedCountedAndFollowed) {
  StreamOptions options;
  Stream stream(options);
  const auto host = [](int k) { return kHostBaseNs + k * kSweepNs + kLastStepNs; };
  std::vector<LaserScan> before = feed(stream, 3'600'000, 100, host);  // an hour after power-up
  ASSERT_EQ(before.size(), 100u);
  // Rebooted: the counter starts again near 0 while host time runs on.
  std::vector<LaserScan> after;
  for (int k = 100; k < 200; ++k) {
    stream.add(full_scan(static_cast<std::uint32_t>(40 + (k - 100) * 25)), host(k), after);
  }
  EXPECT_EQ(stream.counters().clock_resets, 1u);
  EXPECT_EQ(stream.counters().off_timeline, options.clock_reset_scans - 1);
  ASSERT_EQ(after.size(), 100u - (options.clock_reset_scans - 1));
  EXPECT_NE(stream.last_error().find("stepped back"), std::string::npos) << stream.last_error();
  // On the new timeline scans are again placed at host time, 25 ms apart.
  for (std::size_t k = 1; k < after.size(); ++k) {
    EXPECT_EQ(after[k].first_step_ns - after[k - 1].first_step_ns, kSweepNs);
  }
  const TimeNs expected_first = kHostBaseNs + (100 + options.clock_reset_scans - 1) * kSweepNs + 3'125'000;
  EXPECT_EQ(after.front().first_step_ns, expected_first);
  EXPECT_GT(after.front().sequence, before.back().sequence);
}

TEST(HokuyoStreamTest, RebootAfterHalfTheModulusLooksForwardAndIsDetectedToo) {
  Stream stream;
  const auto host = [](int k) { return kHostBaseNs + k * kSweepNs + kLastStepNs; };
  feed(stream, 10'000'000, 50, host);  // 2.8 h after power-up: a restart at 0 unwraps as a wrap
  std::vector<LaserScan> after;
  for (int k = 50; k < 100; ++k) stream.add(full_scan(static_cast<std::uint32_t>((k - 50) * 25)), host(k), after);
  EXPECT_EQ(stream.counters().clock_resets, 1u);
  EXPECT_NE(stream.last_error().find("forward"), std::string::npos) << stream.last_error();
}

TEST(HokuyoStreamTest, OneCorruptStampIsDroppedWithoutAReset) {
  Stream stream;
  std::vector<LaserScan> scans;
  for (int k = 0; k < 40; ++k) {
    const std::uint32_t stamp = k == 20 ? 12345u : static_cast<std::uint32_t>(1'000'000 + 25 * k);
    stream.add(full_scan(stamp), kHostBaseNs + k * kSweepNs + kLastStepNs, scans);
  }
  EXPECT_EQ(scans.size(), 39u);
  EXPECT_EQ(stream.counters().off_timeline, 1u);
  EXPECT_EQ(stream.counters().clock_resets, 0u);
}

// A recording replayed at 10x: host receive times 2.5 ms apart, sensor stamps 25 ms apart. The
// scans must keep the sensor's intervals (ARCHITECTURE.md "Time"); this relies on the
// OffsetEstimator's bounded rate of change. Its settling budget (a late first sample, 50 ms) is
// spent on the first three scans, whose intervals it shortens; from then on they hold.
TEST(HokuyoStreamTest, TenTimesFasterReplayKeepsSensorIntervals) {
  Stream stream;
  const std::vector<LaserScan> scans =
      feed(stream, 200'000, 400, [](int k) { return kHostBaseNs + k * (kSweepNs / 10) + kLastStepNs; });
  ASSERT_EQ(scans.size(), 400u);
  EXPECT_EQ(stream.counters().clock_resets, 0u);
  const TimeNs settling_ns = OffsetEstimator::kDefaultSettleNs;
  const auto settled = static_cast<std::size_t>(settling_ns / (kSweepNs - kSweepNs / 10)) + 2;
  EXPECT_LE(settled, 5u);
  for (std::size_t k = settled; k < scans.size(); ++k) {
    EXPECT_NEAR(static_cast<double>(scans[k].first_step_ns - scans[k - 1].first_step_ns),
                static_cast<double>(kSweepNs), 1e6)
        << k;
  }
}

TEST(HokuyoStreamTest, GarbageAndCorruptScansResynchronise) {
  std::string bytes;
  bytes += "\x01\xff garbage line\n\n";
  bytes += full_scan(0);
  std::string corrupt = full_scan(25);
  corrupt[40] = corrupt[40] == '0' ? '1' : '0';  // a data character: that block's sum fails
  bytes += corrupt;
  bytes += "noise without a line end";
  bytes += "\n\n";
  bytes += full_scan(50);
  bytes += full_scan(75);

  // Whole, and split at random points: the same scans.
  std::vector<std::vector<LaserScan>> runs;
  std::mt19937 random(9);
  for (int run = 0; run < 20; ++run) {
    Stream stream;
    std::vector<LaserScan> scans;
    std::size_t at = 0;
    while (at < bytes.size()) {
      const std::size_t n = run == 0 ? bytes.size() : 1 + random() % 300;
      stream.add(std::string_view(bytes).substr(at, n), kHostBaseNs + 100 * kSweepNs, scans);
      at += n;
    }
    ASSERT_EQ(scans.size(), 3u) << run;
    EXPECT_EQ(stream.counters().scans, 3u);
    EXPECT_GE(stream.counters().parser_drops(), 2u);
    EXPECT_EQ(stream.counters().parser_errors[static_cast<std::size_t>(scip::DecodeError::kBadSum)], 1u);
    EXPECT_FALSE(stream.last_error().empty());
    runs.push_back(std::move(scans));
  }
  for (const auto& scans : runs) {
    for (std::size_t i = 0; i < scans.size(); ++i) {
      EXPECT_EQ(scans[i].first_step_ns, runs[0][i].first_step_ns);
      EXPECT_EQ(scans[i].sequence, runs[0][i].sequence);
    }
  }
}

TEST(HokuyoStreamTest, NonScanRepliesAndScanErrorsAreCounted) {
  std::string bytes;
  scip::append_status_reply("QT", scip::kStatusOk, bytes);
  scip::append_status_reply("MD0000108001000", scip::kStatusOk, bytes);  // acknowledgement
  scip::append_time_reply("TM1", 77, bytes);
  bytes += full_scan(0);
  scip::append_status_reply("MD0000108001000", scip::kStatusHardwareTrouble, bytes);  // laser malfunction
  Stream stream;
  std::vector<LaserScan> scans;
  std::vector<scip::Reply> replies;
  stream.add(bytes, kHostBaseNs, scans, &replies);
  EXPECT_EQ(scans.size(), 1u);
  ASSERT_EQ(replies.size(), 4u);
  EXPECT_EQ(replies[2].kind, scip::ReplyKind::kTime);
  EXPECT_EQ(stream.counters().other_replies, 4u);
  EXPECT_EQ(stream.counters().scan_errors, 1u);
  EXPECT_NE(stream.last_error().find("50"), std::string::npos);
}

TEST(HokuyoStreamTest, AReplyCutByAReconnectIsCounted) {
  Stream stream;
  std::vector<LaserScan> scans;
  const std::string scan = full_scan(0);
  stream.add(std::string_view(scan).substr(0, 500), kHostBaseNs, scans);
  stream.reset_connection();
  stream.add(scan, kHostBaseNs + kSweepNs, scans);
  EXPECT_EQ(scans.size(), 1u);
  EXPECT_EQ(stream.counters().truncated_replies, 1u);
  stream.reset_connection();  // nothing partial: nothing counted
  EXPECT_EQ(stream.counters().truncated_replies, 1u);
  EXPECT_EQ(stream.counters().drops(), 1u);
}

}  // namespace
}  // namespace motl::hokuyo
