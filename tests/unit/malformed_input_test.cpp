// Every file of tests/data/malformed goes through the real path (a loopback UDP socket into
// UdpSource and vlp16::Stream for payloads, PcapSource for captures) and must give the counted
// drop or the clear error that EXPECTED names — never a crash, never a decoded point.

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/udp_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "udp_test_util.hpp"

namespace motl {
namespace {

const std::string kDir = std::string(MOTL_TEST_DATA_DIR) + "/malformed/";

std::vector<std::pair<std::string, std::string>> expected_outcomes() {
  std::ifstream in(kDir + "EXPECTED");
  std::vector<std::pair<std::string, std::string>> out;
  std::string name, outcome;
  while (in >> name >> outcome) out.emplace_back(name, outcome);
  return out;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(MalformedInputTest, FolderIsComplete) {
  EXPECT_GE(expected_outcomes().size(), 20u);
}

TEST(MalformedInputTest, PayloadsOverRealUdpAreDroppedAndCountedByReason) {
  UdpSource source({"127.0.0.1", {0, 0}, "", "", 1 << 20});
  const std::vector<std::uint16_t> ports = source.bound_ports();
  vlp16::StreamOptions options;
  options.data_port = ports[0];
  options.position_port = ports[1];
  test::UdpSender sender;
  for (const auto& [name, outcome] : expected_outcomes()) {
    if (name.size() < 4 || name.substr(name.size() - 4) != ".bin") continue;
    SCOPED_TRACE(name);
    const std::vector<std::uint8_t> bytes = read_file(kDir + name);
    vlp16::Stream stream(options);
    const bool position = name.rfind("position_", 0) == 0;
    sender.send(position ? ports[1] : ports[0], bytes.data(), bytes.size());
    Datagram d;
    const SourceStats before = source.stats();
    const ReadResult got = source.read(d, std::chrono::milliseconds(2000));
    if (outcome == "truncated") {
      EXPECT_EQ(got, ReadResult::kTimeout);
      EXPECT_EQ(source.stats().truncated, before.truncated + 1);
      continue;
    }
    ASSERT_EQ(got, ReadResult::kDatagram);
    EXPECT_EQ(d.size, bytes.size());
    std::vector<Revolution> revolutions;
    const vlp16::DecodeError error = stream.add(d, revolutions);
    EXPECT_NE(error, vlp16::DecodeError::kNone);
    if (outcome != "any_error") {
      EXPECT_STREQ(vlp16::to_string(error), outcome.c_str());
    }
    EXPECT_EQ(stream.counters().drops(), 1u);
    EXPECT_EQ(stream.counters().points, 0u);
    EXPECT_FALSE(stream.last_error().empty());
    EXPECT_FALSE(stream.finish().has_value());
  }
}

TEST(MalformedInputTest, CapturesGiveCountedDropsOrClearErrors) {
  for (const auto& [name, outcome] : expected_outcomes()) {
    if (name.size() < 5 || name.substr(name.size() - 5) != ".pcap") continue;
    SCOPED_TRACE(name);
    if (outcome == "open_error") {
      try {
        PcapSource source({kDir + name, {}});
        ADD_FAILURE() << "opened";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
      continue;
    }
    PcapSource source({kDir + name, {}});
    Datagram d;
    EXPECT_EQ(source.read(d, {}), ReadResult::kEndOfStream);
    const SourceStats s = source.stats();
    EXPECT_EQ(s.datagrams, 0u);
    if (outcome == "error") {
      EXPECT_NE(s.error.find("truncated"), std::string::npos) << s.error;
    } else if (outcome == "truncated") {
      EXPECT_EQ(s.truncated, 1u);
    } else if (outcome == "malformed") {
      EXPECT_EQ(s.malformed, 1u);
    } else if (outcome == "filtered") {
      EXPECT_EQ(s.filtered, 1u);
    } else {
      ADD_FAILURE() << "unknown outcome " << outcome;
    }
  }
}

TEST(MalformedInputTest, RandomMutationsOfARealPacketNeverCrashTheDecoder) {
  PcapSource source({std::string(MOTL_TEST_DATA_DIR) + "/vlp16_real_84packets.pcap", {}});
  Datagram real;
  ASSERT_EQ(source.read(real, {}), ReadResult::kDatagram);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  vlp16::Stream stream;
  std::vector<Revolution> revolutions;
  std::uint64_t accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    Datagram d = real;
    d.size = static_cast<std::uint16_t>(next() % 8 == 0 ? next() % 1207 : 1206);
    const int flips = 1 + static_cast<int>(next() % 6);
    for (int f = 0; f < flips; ++f) d.bytes[next() % 1206] = static_cast<std::uint8_t>(next());
    d.host_stamp_ns = real.host_stamp_ns + i;
    if (stream.add(d, revolutions) == vlp16::DecodeError::kNone) ++accepted;
  }
  const auto& c = stream.counters();
  EXPECT_EQ(c.data_packets, accepted);
  EXPECT_EQ(c.data_packets + c.drops(), 20000u);
  for (const Revolution& r : revolutions) {
    for (const LidarPoint& p : r.points) {
      ASSERT_LE(p.distance_m, 131.07f);  // 65535 · 2 mm
      ASSERT_GE(p.azimuth_deg, 0.0f);
      ASSERT_LT(p.azimuth_deg, 360.0f);
    }
  }
}

}  // namespace
}  // namespace motl
