// SCIP 2.0 encoder (the simulated sensor's side) against the decoder: bytes of real UTM-30LX
// replies, every reply kind, every value width, random scans, and every chunking.

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "motl/drivers/scip_codec.hpp"
#include "motl/drivers/scip_encoder.hpp"

namespace motl::scip {
namespace {

std::vector<Reply> parse_all(std::string_view bytes, ReplyParser& parser) {
  std::vector<Reply> out;
  Reply reply;
  while (parser.parse(bytes, reply)) out.push_back(reply);
  EXPECT_TRUE(bytes.empty());
  return out;
}
std::vector<Reply> parse_all(std::string_view bytes) {
  ReplyParser parser;
  std::vector<Reply> replies = parse_all(bytes, parser);
  EXPECT_EQ(parser.counters().drops(), 0u) << to_string(parser.last_error());
  return replies;
}

std::vector<std::uint32_t> random_values(std::mt19937& random, std::size_t count, std::uint32_t max) {
  std::vector<std::uint32_t> out(count);
  for (auto& v : out) v = static_cast<std::uint32_t>(random() % (std::uint64_t{max} + 1));
  return out;
}

std::uint32_t max_distance(ScanType type) {
  return type == ScanType::kMs ? (1u << 12) - 1 : (1u << 18) - 1;
}

// --- Bytes of real sensors --------------------------------------------------------------------

TEST(ScipEncoderTest, InfoLinesAreThoseOfARealSensor) {
  // Captured from a UTM-30LX-EW: the sum covers "KEY:value" without the ';'.
  std::string out;
  append_info_line("DMIN", "23", out);
  append_info_line("AMAX", "1080", out);
  append_info_line("SCAN", "2400", out);
  append_info_line("MODL", "UTM-30LX-EW", out);
  EXPECT_EQ(out, "DMIN:23;7\nAMAX:1080;Z\nSCAN:2400;U\nMODL:UTM-30LX-EW;I\n");
}

TEST(ScipEncoderTest, StatusRepliesAndTheScanAcknowledgement) {
  std::string out;
  append_status_reply("QT", kStatusOk, out);
  EXPECT_EQ(out, "QT\n00P\n\n");
  out.clear();
  append_status_reply("MD0000108001000", kStatusOk, out);
  EXPECT_EQ(out, "MD0000108001000\n00P\n\n");
  out.clear();
  append_status_reply("BM", kStatusLaserAlreadyOn, out);
  EXPECT_EQ(out, "BM\n02R\n\n");

  const std::vector<Reply> replies = parse_all("QT\n00P\n\nBM\n01Q\n\nXX\n0Ee\n\n");
  ASSERT_EQ(replies.size(), 3u);
  out.clear();
  append_status_reply("QT", "00", out);
  append_status_reply("BM", kStatusLaserMalfunction, out);
  append_status_reply("XX", kStatusUndefined, out);
  EXPECT_EQ(out, "QT\n00P\n\nBM\n01Q\n\nXX\n0Ee\n\n");
  EXPECT_EQ(replies[2].status, "0E");
  EXPECT_EQ(replies[2].kind, ReplyKind::kStatus);
}

TEST(ScipEncoderTest, TimeRepliesCarryThe24BitCounter) {
  for (const std::uint32_t t : {0u, 1u, 4095u, 16'777'215u, 16'777'216u + 7u}) {
    std::string out;
    append_time_reply("TM1", t, out);
    const std::vector<Reply> replies = parse_all(out);
    ASSERT_EQ(replies.size(), 1u);
    EXPECT_EQ(replies[0].kind, ReplyKind::kTime);
    EXPECT_EQ(replies[0].timestamp_ms, t & 0xFFFFFFu);
  }
}

TEST(ScipEncoderTest, VvPpIiRoundTripWithTheUtm30lxValues) {
  std::string out;
  append_version_reply("VV", utm30lx::version_info(), out);
  append_parameters_reply("PP", utm30lx::parameters(), out);
  append_state_reply("II", utm30lx::state(true, 123456, false), out);
  const std::vector<Reply> replies = parse_all(out);
  ASSERT_EQ(replies.size(), 3u);

  EXPECT_EQ(replies[0].kind, ReplyKind::kVersion);
  EXPECT_EQ(replies[0].version.vendor, "Hokuyo Automatic Co.,Ltd.");
  EXPECT_EQ(replies[0].version.product, "SOKUIKI Sensor TOP-URG UTM-30LX");
  EXPECT_EQ(replies[0].version.protocol, "SCIP 2.0");
  EXPECT_EQ(replies[0].version.serial, "H0902680");

  const SensorParameters& p = replies[1].parameters;
  EXPECT_EQ(replies[1].kind, ReplyKind::kParameters);
  EXPECT_EQ(p.model, "UTM-30LX");
  EXPECT_EQ(p.min_distance_mm, 23u);
  EXPECT_EQ(p.max_distance_mm, 60000u);
  EXPECT_EQ(p.steps_per_turn, 1440u);
  EXPECT_EQ(p.first_step, 0u);
  EXPECT_EQ(p.last_step, 1080u);
  EXPECT_EQ(p.front_step, 540u);
  EXPECT_EQ(p.scan_rpm, 2400u);
  // The PP lines a real sensor sends, byte for byte (its model name aside).
  EXPECT_NE(out.find("DMIN:23;7\nDMAX:60000;J\nARES:1440;^\nAMIN:0;?\nAMAX:1080;Z\nAFRT:540;0\nSCAN:2400;U\n"),
            std::string::npos);

  EXPECT_EQ(replies[2].kind, ReplyKind::kState);
  EXPECT_EQ(replies[2].state.laser, "ON");
  EXPECT_EQ(replies[2].state.state.rfind("Stable", 0), 0u);
  EXPECT_EQ(utm30lx::state(false, 0, true).state.rfind("Stable", 0), std::string::npos);
}

// --- Scans ------------------------------------------------------------------------------------

TEST(ScipEncoderTest, ScanReplyHasTheEchoStatusTimestampAndBlocks) {
  ScanRequest request{ScanType::kMd, 0, 1080, 1, 0, 0};
  std::vector<std::uint32_t> d(1081, 1234);
  std::string out;
  ASSERT_TRUE(append_scan_reply(request, "", 5432, d, {}, out));
  const std::string head = "MD0000108001000\n99b\n";
  ASSERT_EQ(out.compare(0, head.size(), head), 0);
  // 1081 values × 3 characters = 3243 = 50 full blocks + 43.
  std::size_t lines = 0, full = 0;
  std::size_t at = head.size();
  while (at < out.size()) {
    const std::size_t end = out.find('\n', at);
    const std::size_t size = end - at;
    if (size == kDataBlockChars + 1) ++full;
    ++lines;
    at = end + 1;
  }
  EXPECT_EQ(lines, 1 + 51 + 1);  // timestamp, data blocks, empty line
  EXPECT_EQ(full, 50u);
  EXPECT_EQ(out.substr(out.size() - 2), "\n\n");
}

TEST(ScipEncoderTest, EveryWidthRoundTrips) {
  std::mt19937 random(11);
  for (const ScanType type : {ScanType::kMd, ScanType::kMs, ScanType::kMe}) {
    const std::uint32_t max = max_distance(type);
    std::vector<std::uint32_t> d = {0, 1, 22, 23, 63, 64, max - 1, max};
    std::vector<std::uint32_t> in = {0, 1, 63, 64, 4095, 4096, (1u << 18) - 2, (1u << 18) - 1};
    ScanRequest request{type, 100, static_cast<std::uint16_t>(100 + d.size() - 1), 1, 0, 0};
    std::string out;
    ASSERT_TRUE(append_scan_reply(request, "", 99, d, in, out));
    const std::vector<Reply> replies = parse_all(out);
    ASSERT_EQ(replies.size(), 1u);
    EXPECT_EQ(replies[0].kind, ReplyKind::kScan);
    EXPECT_EQ(replies[0].scan.distance_mm, d);
    if (type == ScanType::kMe) {
      EXPECT_EQ(replies[0].scan.intensity, in);
    } else {
      EXPECT_TRUE(replies[0].scan.intensity.empty());
    }
    // One more than the width holds is refused, with nothing appended.
    d.back() = max + 1;
    std::string refused = "x";
    EXPECT_FALSE(append_scan_reply(request, "", 99, d, in, refused));
    EXPECT_EQ(refused, "x");
  }
}

TEST(ScipEncoderTest, RefusesCountsThatDoNotMatchTheRequest) {
  std::string out;
  const ScanRequest request{ScanType::kMd, 0, 1080, 3, 0, 0};  // 361 clusters
  EXPECT_FALSE(append_scan_reply(request, "", 0, std::vector<std::uint32_t>(1081, 100), {}, out));
  EXPECT_TRUE(append_scan_reply(request, "", 0, std::vector<std::uint32_t>(361, 100), {}, out));
  out.clear();
  const ScanRequest me{ScanType::kMe, 0, 10, 1, 0, 0};
  EXPECT_FALSE(append_scan_reply(me, "", 0, std::vector<std::uint32_t>(11, 100), std::vector<std::uint32_t>(10, 1), out));
  EXPECT_TRUE(out.empty());
  const ScanRequest too_many{ScanType::kMd, 0, 1080, 1, 0, 100};  // 3 digits of count
  EXPECT_FALSE(append_scan_reply(too_many, "", 0, std::vector<std::uint32_t>(1081, 100), {}, out));
}

TEST(ScipEncoderTest, RemainingCountAndTagAreEchoed) {
  const ScanRequest request{ScanType::kMs, 44, 725, 3, 1, 2};
  std::mt19937 random(3);
  const std::vector<std::uint32_t> d = random_values(random, expected_values(request), 4095);
  std::string out;
  ASSERT_TRUE(append_scan_reply(request, "motl", 77, d, {}, out));
  EXPECT_EQ(out.rfind("MS0044072503102;motl\n99b\n", 0), 0u);
  const std::vector<Reply> replies = parse_all(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].scan.remaining_scans, 2);
  EXPECT_EQ(replies[0].scan.request.cluster_count, 3);
  EXPECT_EQ(replies[0].scan.request.scan_interval, 1);
  EXPECT_EQ(replies[0].timestamp_ms, 77u);
}

TEST(ScipEncoderTest, SingleScanRepliesAreWellFramed) {
  std::string out;
  ASSERT_TRUE(append_single_scan_reply("GD0000108001", ScanType::kMd, 1, std::vector<std::uint32_t>(1081, 5000), {},
                                       out));
  EXPECT_EQ(out.rfind("GD0000108001\n00P\n", 0), 0u);
  const std::vector<Reply> replies = parse_all(out);
  ASSERT_EQ(replies.size(), 1u);
  // The decoder does not interpret GD: a framed reply with sum-checked lines.
  EXPECT_EQ(replies[0].kind, ReplyKind::kOther);
  EXPECT_EQ(replies[0].body_lines, 1u + 51u);
}

TEST(ScipEncoderTest, RandomScansRoundTrip) {
  std::mt19937 random(2024);
  for (int trial = 0; trial < 300; ++trial) {
    ScanRequest request;
    request.type = static_cast<ScanType>(random() % 3);
    request.start_step = static_cast<std::uint16_t>(random() % 1081);
    request.end_step = static_cast<std::uint16_t>(request.start_step + random() % (1081 - request.start_step));
    request.cluster_count = static_cast<std::uint8_t>(random() % 100);
    request.scan_interval = static_cast<std::uint8_t>(random() % 10);
    request.scan_count = static_cast<std::uint8_t>(random() % 100);
    const std::size_t n = expected_values(request);
    const std::vector<std::uint32_t> d = random_values(random, n, max_distance(request.type));
    const std::vector<std::uint32_t> in =
        request.type == ScanType::kMe ? random_values(random, n, (1u << 18) - 1) : std::vector<std::uint32_t>{};
    const std::uint32_t stamp = static_cast<std::uint32_t>(random() & 0xFFFFFF);
    std::string out;
    ASSERT_TRUE(append_scan_reply(request, "", stamp, d, in, out));
    const std::vector<Reply> replies = parse_all(out);
    ASSERT_EQ(replies.size(), 1u) << trial;
    const Reply& r = replies[0];
    EXPECT_EQ(r.kind, ReplyKind::kScan);
    EXPECT_EQ(r.timestamp_ms, stamp);
    EXPECT_EQ(r.scan.remaining_scans, request.scan_count);
    EXPECT_EQ(r.scan.request.start_step, request.start_step);
    EXPECT_EQ(r.scan.request.end_step, request.end_step);
    EXPECT_EQ(r.scan.distance_mm, d);
    EXPECT_EQ(r.scan.intensity, in);
  }
}

// One stream of every reply kind, fed split at every byte offset: the same replies.
TEST(ScipEncoderTest, EveryReplyKindSplitAtEveryByteParsesTheSame) {
  std::mt19937 random(5);
  std::string stream;
  append_status_reply("QT", kStatusOk, stream);
  append_status_reply("SCIP2.0", kStatusUndefined, stream);
  append_version_reply("VV", utm30lx::version_info(), stream);
  append_parameters_reply("PP", utm30lx::parameters(), stream);
  append_state_reply("II", utm30lx::state(false, 42, false), stream);
  append_status_reply("BM", kStatusOk, stream);
  append_status_reply("TM0", kStatusOk, stream);
  append_time_reply("TM1", 0xABCDEF, stream);
  append_status_reply("TM2", kStatusOk, stream);
  const ScanRequest me{ScanType::kMe, 0, 1080, 1, 0, 0};
  append_status_reply("ME0000108001000", kStatusOk, stream);
  ASSERT_TRUE(append_scan_reply(me, "", 1000, random_values(random, 1081, 60000), random_values(random, 1081, 9000),
                                stream));
  const ScanRequest ms{ScanType::kMs, 0, 1080, 2, 0, 1};
  ASSERT_TRUE(append_scan_reply(ms, "", 1025, random_values(random, 541, 4095), {}, stream));
  const std::vector<Reply> whole = parse_all(stream);
  ASSERT_EQ(whole.size(), 12u);

  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    ReplyParser parser;
    std::vector<Reply> first = parse_all(std::string_view(stream).substr(0, cut), parser);
    const std::vector<Reply> second = parse_all(std::string_view(stream).substr(cut), parser);
    first.insert(first.end(), second.begin(), second.end());
    ASSERT_EQ(first.size(), whole.size()) << "cut at " << cut;
    for (std::size_t i = 0; i < whole.size(); ++i) {
      EXPECT_EQ(first[i].kind, whole[i].kind);
      EXPECT_EQ(first[i].echo, whole[i].echo);
      EXPECT_EQ(first[i].status, whole[i].status);
      EXPECT_EQ(first[i].timestamp_ms, whole[i].timestamp_ms);
      EXPECT_EQ(first[i].scan.distance_mm, whole[i].scan.distance_mm);
      EXPECT_EQ(first[i].scan.intensity, whole[i].scan.intensity);
      EXPECT_EQ(first[i].parameters.scan_rpm, whole[i].parameters.scan_rpm);
      EXPECT_EQ(first[i].version.serial, whole[i].version.serial);
    }
    EXPECT_EQ(parser.counters().drops(), 0u);
  }
}

}  // namespace
}  // namespace motl::scip
