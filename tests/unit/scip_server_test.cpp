// The simulated UTM-30LX's SCIP responder, read back with the driver's reply parser: the
// handshake real clients do, MD/MS/ME/GD with their parameters and errors, time-adjust mode,
// laser states and the injected faults.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "motl/drivers/scip_codec.hpp"
#include "motl/sim/scip_server.hpp"

namespace motl::sim {
namespace {

constexpr TimeNs kSweepNs = 25 * kNsPerMs;

struct Harness {
  explicit Harness(ScipFaults faults = {}, std::uint32_t first_stamp_ms = 1000)
      : source(first_stamp_ms), responder(source, faults) {}

  std::vector<scip::Reply> send(std::string_view command) {
    std::string out;
    responder.receive(command, now_ns, out);
    return parse(out);
  }
  std::vector<scip::Reply> sweep(int count = 1) {
    std::vector<scip::Reply> replies;
    for (int i = 0; i < count; ++i) {
      now_ns += kSweepNs;
      std::string out;
      responder.sweep(now_ns, out);
      const std::vector<scip::Reply> r = parse(out);
      replies.insert(replies.end(), r.begin(), r.end());
    }
    return replies;
  }
  std::vector<scip::Reply> parse(std::string_view bytes) {
    std::vector<scip::Reply> out;
    scip::Reply reply;
    while (parser.parse(bytes, reply)) out.push_back(reply);
    return out;
  }
  std::string status_of(std::string_view command) {
    const std::vector<scip::Reply> r = send(command);
    return r.size() == 1 ? r[0].status : "no single reply";
  }

  SyntheticScanSource source;
  ScipResponder responder;
  scip::ReplyParser parser;
  TimeNs now_ns = 0;
};

// What the synthetic source measured at step s of sweep k (0-based).
std::uint32_t synthetic_mm(std::size_t s, std::uint64_t k, std::uint32_t base_mm = 2000) {
  if (s % 97 == 5) return 0;
  if (s % 89 == 3) return 22;
  return base_mm + static_cast<std::uint32_t>(10 * ((s + k) % 100));
}

TEST(ScipServerTest, AnswersTheHandshakeOfRealClients) {
  Harness h;
  std::vector<scip::Reply> r = h.send("QT\nSCIP2.0\nVV\nPP\nII\n");
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0].echo, "QT");
  EXPECT_EQ(r[0].status, "00");
  EXPECT_EQ(r[1].status, "0E");  // a SCIP 2.0-only sensor does not know the switch
  EXPECT_EQ(r[2].kind, scip::ReplyKind::kVersion);
  EXPECT_EQ(r[2].version.protocol, "SCIP 2.0");
  EXPECT_EQ(r[3].kind, scip::ReplyKind::kParameters);
  EXPECT_EQ(r[3].parameters.last_step, 1080u);
  EXPECT_EQ(r[3].parameters.scan_rpm, 2400u);
  EXPECT_EQ(r[4].kind, scip::ReplyKind::kState);
  EXPECT_EQ(r[4].state.laser, "OFF");
  EXPECT_EQ(h.parser.counters().drops(), 0u);

  EXPECT_EQ(h.status_of("BM\n"), "00");
  EXPECT_TRUE(h.responder.laser_on());
  EXPECT_EQ(h.status_of("BM\n"), "02");
  EXPECT_EQ(h.send("II\n").at(0).state.laser, "ON");
  EXPECT_EQ(h.status_of("QT\n"), "00");
  EXPECT_FALSE(h.responder.laser_on());
}

TEST(ScipServerTest, CommandsSplitAnywhereAndAnyLineEndGiveTheSameReplies) {
  const std::string commands = "QT\r\nPP\rBM\nVV\r\n";
  Harness whole;
  const std::vector<scip::Reply> expected = whole.send(commands);
  ASSERT_EQ(expected.size(), 4u);
  for (std::size_t cut = 0; cut <= commands.size(); ++cut) {
    Harness h;
    std::vector<scip::Reply> r = h.send(std::string_view(commands).substr(0, cut));
    const std::vector<scip::Reply> rest = h.send(std::string_view(commands).substr(cut));
    r.insert(r.end(), rest.begin(), rest.end());
    ASSERT_EQ(r.size(), expected.size()) << cut;
    for (std::size_t i = 0; i < r.size(); ++i) {
      EXPECT_EQ(r[i].echo, expected[i].echo);
      EXPECT_EQ(r[i].status, expected[i].status);
    }
  }
}

TEST(ScipServerTest, FiniteMdCountsTheRemainingScansDown) {
  Harness h;
  EXPECT_EQ(h.status_of("MD0000108001003\n"), "00");  // switches the laser on itself
  EXPECT_TRUE(h.responder.laser_on());
  const std::vector<scip::Reply> scans = h.sweep(6);
  ASSERT_EQ(scans.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(scans[i].kind, scip::ReplyKind::kScan);
    EXPECT_EQ(scans[i].scan.remaining_scans, 2 - i);
    EXPECT_EQ(scans[i].timestamp_ms, 1000 + 25 * i);
    ASSERT_EQ(scans[i].scan.distance_mm.size(), 1081u);
    for (std::size_t s = 0; s < 1081; s += 53) EXPECT_EQ(scans[i].scan.distance_mm[s], synthetic_mm(s, i)) << s;
  }
  EXPECT_FALSE(h.responder.scanning());
  EXPECT_EQ(h.responder.counters().scans_sent, 3u);
}

TEST(ScipServerTest, InfiniteScansHonourTheIntervalUntilQt) {
  Harness h;
  EXPECT_EQ(h.status_of("MD0000108001200;motl\n"), "00");
  const std::vector<scip::Reply> scans = h.sweep(9);  // every third sweep
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_EQ(scans[0].echo, "MD0000108001200;motl");
  EXPECT_EQ(scans[1].timestamp_ms - scans[0].timestamp_ms, 75u);
  EXPECT_EQ(scans[2].scan.remaining_scans, 0);
  EXPECT_EQ(h.status_of("QT\n"), "00");
  EXPECT_TRUE(h.sweep(5).empty());
}

TEST(ScipServerTest, ClusterCountSendsTheNearestRangeOfEachGroup) {
  Harness h;
  h.send("MD0100030003000\n");  // steps 100..300 in groups of 3: 67 values
  const std::vector<scip::Reply> scans = h.sweep();
  ASSERT_EQ(scans.size(), 1u);
  const std::vector<std::uint32_t>& d = scans[0].scan.distance_mm;
  ASSERT_EQ(d.size(), 67u);
  for (std::size_t j = 0; j < d.size(); ++j) {
    std::uint32_t best = 0;
    bool have_range = false;
    for (std::size_t s = 100 + 3 * j; s <= std::min<std::size_t>(300, 100 + 3 * j + 2); ++s) {
      const std::uint32_t v = synthetic_mm(s, 0);
      if (v >= 23 && (!have_range || v < best)) {
        best = v;
        have_range = true;
      }
    }
    EXPECT_EQ(d[j], best) << j;
  }
}

TEST(ScipServerTest, MeCarriesIntensitiesAndMsSaturates) {
  Harness me;
  me.send("ME0000108001001\n");
  std::vector<scip::Reply> scans = me.sweep();
  ASSERT_EQ(scans.size(), 1u);
  ASSERT_EQ(scans[0].scan.intensity.size(), 1081u);
  EXPECT_EQ(scans[0].scan.intensity[500], 1500u);

  Harness ms(ScipFaults{}, 0);
  SyntheticScanSource far(0, 10000);  // beyond MS's 4095 mm
  ScipResponder responder(far);
  std::string out;
  responder.receive("MS0000108001001\n", 0, out);
  responder.sweep(kSweepNs, out);
  scans = ms.parse(out);
  ASSERT_EQ(scans.size(), 2u);
  ASSERT_EQ(scans[1].kind, scip::ReplyKind::kScan);
  EXPECT_EQ(scans[1].scan.distance_mm[0], 4095u);
  EXPECT_EQ(scans[1].scan.distance_mm[5], 0u);  // an error code stays one
}

TEST(ScipServerTest, BadScanParametersGetTheirStatus) {
  Harness h;
  EXPECT_EQ(h.status_of("MD00x0108001000\n"), "01");
  EXPECT_EQ(h.status_of("MD0000108x01000\n"), "02");
  EXPECT_EQ(h.status_of("MD000010800x000\n"), "03");
  EXPECT_EQ(h.status_of("MD0000108100000\n"), "04");  // end 1081 > AMAX
  EXPECT_EQ(h.status_of("MD0500040001000\n"), "05");
  EXPECT_EQ(h.status_of("MD00001080010x0\n"), "07");
  EXPECT_EQ(h.status_of("MD000010800100x\n"), "07");
  EXPECT_EQ(h.status_of("MD0000108001x00\n"), "06");
  EXPECT_FALSE(h.responder.scanning());
  EXPECT_EQ(h.responder.counters().error_replies, 8u);
}

TEST(ScipServerTest, SingleScansNeedTheLaser) {
  Harness h;
  EXPECT_EQ(h.status_of("GD0000108001\n"), "10");
  EXPECT_EQ(h.status_of("BM\n"), "00");
  EXPECT_TRUE(h.send("GD0000108001\n").empty());  // answered with the next sweep
  const std::vector<scip::Reply> r = h.sweep(3);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].echo, "GD0000108001");
  EXPECT_EQ(r[0].status, "00");
  EXPECT_EQ(r[0].body_lines, 1u + 51u);  // timestamp + 3243 characters in 64-character blocks
}

TEST(ScipServerTest, UnknownCommandsAndTimeAdjustMode) {
  Harness h;
  EXPECT_EQ(h.status_of("XY\n"), "0E");
  EXPECT_EQ(h.status_of("VVX\n"), "0E");
  EXPECT_EQ(h.status_of("TM1\n"), "04");
  EXPECT_EQ(h.status_of("TM2\n"), "03");
  EXPECT_EQ(h.status_of("TM3\n"), "01");
  EXPECT_EQ(h.status_of("TM0\n"), "00");
  EXPECT_EQ(h.status_of("TM0\n"), "02");
  EXPECT_EQ(h.status_of("QT\n"), "0E");  // urg_c's sign that the sensor is in time-adjust mode
  h.sweep(4);                           // last sweep stamped 1075 ms
  h.now_ns += 10 * kNsPerMs;
  const std::vector<scip::Reply> t = h.send("TM1\n");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].kind, scip::ReplyKind::kTime);
  EXPECT_EQ(t[0].timestamp_ms, 1085u);
  EXPECT_EQ(h.status_of("TM2\n"), "00");
  EXPECT_EQ(h.status_of("QT\n"), "00");
}

TEST(ScipServerTest, ResetRestartsTheTimeStamp) {
  Harness h;
  h.send("MD0000108001000\n");
  EXPECT_EQ(h.sweep(2).back().timestamp_ms, 1025u);
  EXPECT_EQ(h.status_of("RS\n"), "00");
  EXPECT_FALSE(h.responder.scanning());
  h.send("MD0000108001000\n");
  const std::vector<scip::Reply> r = h.sweep(2);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].timestamp_ms, 0u);
  EXPECT_EQ(r[1].timestamp_ms, 25u);
}

TEST(ScipServerTest, GarbledLinesAndWrongSumsAreDropsForTheParser) {
  ScipFaults faults;
  faults.garble_every_scans = 2;
  faults.bad_sum_every_scans = 3;
  Harness h(faults);
  h.send("MD0000108001000\n");
  const std::vector<scip::Reply> scans = h.sweep(12);
  // Scans 2,4,6,8,10,12 garbled; 3,9 with a wrong sum only (6 and 12 are both).
  EXPECT_EQ(scans.size(), 12u - 6u - 2u);
  const auto& errors = h.parser.counters().errors;
  EXPECT_EQ(errors[static_cast<std::size_t>(scip::DecodeError::kBadCharacter)], 6u);
  EXPECT_EQ(errors[static_cast<std::size_t>(scip::DecodeError::kBadSum)], 2u);
  EXPECT_EQ(h.responder.counters().scans_garbled, 6u);
  EXPECT_EQ(h.responder.counters().scans_bad_sum, 4u);
  // The parser resynchronised every time: the last scan is whole.
  EXPECT_EQ(h.sweep().size(), 1u);
}

TEST(ScipServerTest, StallWithholdsEverythingForItsDuration) {
  ScipFaults faults;
  faults.stall_after_scans = 2;
  faults.stall_ns = 100 * kNsPerMs;
  Harness h(faults);
  h.send("MD0000108001000\n");
  EXPECT_EQ(h.sweep(2).size(), 2u);
  EXPECT_TRUE(h.sweep(3).empty());       // 25, 50, 75 ms into the stall
  EXPECT_TRUE(h.send("QT\n").empty());  // commands are not answered either
  h.send("MD0000108001000\n");
  EXPECT_EQ(h.sweep(3).size(), 3u);  // 100 ms after it began: over
  EXPECT_EQ(h.responder.counters().scans_stalled, 3u);
}

TEST(ScipServerTest, DisconnectFaultFiresOnce) {
  ScipFaults faults;
  faults.disconnect_after_scans = 3;
  Harness h(faults);
  h.send("MD0000108001000\n");
  h.sweep(2);
  EXPECT_FALSE(h.responder.take_disconnect());
  h.sweep();
  EXPECT_TRUE(h.responder.take_disconnect());
  EXPECT_FALSE(h.responder.take_disconnect());
  h.sweep(5);
  EXPECT_FALSE(h.responder.take_disconnect());
}

TEST(ScipServerTest, LaserMalfunctionStopsScansAndRefusesTheLaser) {
  ScipFaults faults;
  faults.malfunction_after_scans = 2;
  Harness h(faults);
  h.send("MD0000108001000\n");
  const std::vector<scip::Reply> r = h.sweep(5);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1].kind, scip::ReplyKind::kScan);
  EXPECT_EQ(r[2].kind, scip::ReplyKind::kStatus);
  EXPECT_EQ(r[2].status, "50");
  EXPECT_EQ(r[2].echo, "MD0000108001000");
  EXPECT_FALSE(h.responder.scanning());
  EXPECT_EQ(h.status_of("BM\n"), "01");
  EXPECT_EQ(h.status_of("MD0000108001000\n"), "50");
  EXPECT_EQ(h.send("II\n").at(0).state.state.rfind("Stable", 0), std::string::npos);
  h.responder.set_malfunction(false);
  EXPECT_EQ(h.status_of("BM\n"), "00");
}

}  // namespace
}  // namespace motl::sim
