// pcap reading: link types, VLAN tags, header lengths from the headers, the writer.

#include <gtest/gtest.h>
#include <pcap/pcap.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "motl/drivers/pcap_source.hpp"

namespace motl {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  std::string pattern = (fs::temp_directory_path() / "motl-pcap-XXXXXX").string();
  return fs::path(mkdtemp(pattern.data()));
}

std::vector<std::uint8_t> ipv4_udp(std::uint16_t dst_port, std::size_t payload, std::size_t ip_options = 0) {
  const std::size_t ihl = 20 + ip_options;
  std::vector<std::uint8_t> p(ihl + 8 + payload, 0);
  p[0] = static_cast<std::uint8_t>(0x40 | (ihl / 4));
  const std::size_t total = p.size();
  p[2] = static_cast<std::uint8_t>(total >> 8);
  p[3] = static_cast<std::uint8_t>(total & 0xFF);
  p[8] = 64;
  p[9] = 17;
  p[12] = 192; p[13] = 168; p[14] = 1; p[15] = 201;
  p[16] = 192; p[17] = 168; p[18] = 1; p[19] = 100;
  std::uint8_t* udp = p.data() + ihl;
  udp[0] = 0x09; udp[1] = 0x40;  // 2368
  udp[2] = static_cast<std::uint8_t>(dst_port >> 8);
  udp[3] = static_cast<std::uint8_t>(dst_port & 0xFF);
  udp[4] = static_cast<std::uint8_t>((8 + payload) >> 8);
  udp[5] = static_cast<std::uint8_t>((8 + payload) & 0xFF);
  for (std::size_t i = 0; i < payload; ++i) udp[8 + i] = static_cast<std::uint8_t>(i * 7);
  return p;
}

void write_pcap(const fs::path& path, int dlt, const std::vector<std::vector<std::uint8_t>>& frames) {
  pcap_t* dead = pcap_open_dead(dlt, 65535);
  pcap_dumper_t* dumper = pcap_dump_open(dead, path.c_str());
  ASSERT_NE(dumper, nullptr);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    pcap_pkthdr h{};
    h.ts.tv_sec = 1000;
    h.ts.tv_usec = static_cast<suseconds_t>(i);
    h.caplen = h.len = static_cast<bpf_u_int32>(frames[i].size());
    pcap_dump(reinterpret_cast<u_char*>(dumper), &h, frames[i].data());
  }
  pcap_dump_close(dumper);
  pcap_close(dead);
}

std::vector<std::uint8_t> concat(std::vector<std::uint8_t> head, const std::vector<std::uint8_t>& tail) {
  head.insert(head.end(), tail.begin(), tail.end());
  return head;
}

void expect_payload(const Datagram& d, std::uint16_t port, std::size_t size) {
  EXPECT_EQ(d.dst_port, port);
  EXPECT_EQ(d.src_port, 2368);
  EXPECT_EQ(d.src_ip, 0xC0A801C9u);
  ASSERT_EQ(d.size, size);
  for (std::size_t i = 0; i < size; ++i) ASSERT_EQ(d.bytes[i], static_cast<std::uint8_t>(i * 7)) << i;
}

TEST(PcapSourceTest, ReadsEthernetWithVlanTagsAndIpOptions) {
  const fs::path dir = temp_dir();
  const std::vector<std::uint8_t> eth = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0x08, 0x00};
  const std::vector<std::uint8_t> vlan = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0x81, 0x00, 0x00, 0x05, 0x08, 0x00};
  const std::vector<std::uint8_t> qinq = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0x88, 0xA8, 0, 1, 0x81, 0x00, 0, 5, 0x08, 0x00};
  write_pcap(dir / "eth.pcap", DLT_EN10MB,
             {concat(eth, ipv4_udp(2368, 1206)), concat(vlan, ipv4_udp(8308, 512)),
              concat(qinq, ipv4_udp(2368, 1206, 8)), concat(eth, ipv4_udp(9999, 10))});
  PcapSource source({(dir / "eth.pcap").string(), {2368, 8308}});
  Datagram d;
  ASSERT_EQ(source.read(d, {}), ReadResult::kDatagram);
  expect_payload(d, 2368, 1206);
  EXPECT_EQ(d.host_stamp_ns, 1000 * kNsPerS);
  ASSERT_EQ(source.read(d, {}), ReadResult::kDatagram);
  expect_payload(d, 8308, 512);
  EXPECT_EQ(d.host_stamp_ns, 1000 * kNsPerS + 1000);
  ASSERT_EQ(source.read(d, {}), ReadResult::kDatagram);
  expect_payload(d, 2368, 1206);
  EXPECT_EQ(source.read(d, {}), ReadResult::kEndOfStream);
  EXPECT_EQ(source.stats().datagrams, 3u);
  EXPECT_EQ(source.stats().filtered, 1u);  // port 9999
  fs::remove_all(dir);
}

TEST(PcapSourceTest, ReadsLinuxCookedCapturesV1AndV2) {
  const fs::path dir = temp_dir();
  std::vector<std::uint8_t> sll(16, 0);
  sll[14] = 0x08;
  std::vector<std::uint8_t> sll2(20, 0);
  sll2[0] = 0x08;
  write_pcap(dir / "sll.pcap", DLT_LINUX_SLL, {concat(sll, ipv4_udp(2368, 1206))});
  write_pcap(dir / "sll2.pcap", DLT_LINUX_SLL2, {concat(sll2, ipv4_udp(2368, 1206))});
  for (const char* name : {"sll.pcap", "sll2.pcap"}) {
    PcapSource source({(dir / name).string(), {}});
    Datagram d;
    ASSERT_EQ(source.read(d, {}), ReadResult::kDatagram) << name;
    expect_payload(d, 2368, 1206);
  }
  fs::remove_all(dir);
}

TEST(PcapSourceTest, WriterOutputReadsBackExactly) {
  const fs::path dir = temp_dir();
  std::vector<std::uint8_t> payload(1206);
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i * 7);
  {
    PcapWriter writer((dir / "w.pcap").string());
    for (int i = 0; i < 10; ++i) {
      writer.write(1'767'268'800LL * kNsPerS + i * 1'327'104LL, 0xC0A801C9u, 2368, 0xC0A80164u, 2368,
                   payload.data(), payload.size());
    }
    writer.close();
  }
  PcapSource source({(dir / "w.pcap").string(), {}});
  Datagram d;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(source.read(d, {}), ReadResult::kDatagram);
    expect_payload(d, 2368, 1206);
    // Classic pcap keeps microseconds.
    EXPECT_EQ(d.host_stamp_ns, 1'767'268'800LL * kNsPerS + (i * 1'327'104LL) / 1000 * 1000);
  }
  EXPECT_EQ(source.read(d, {}), ReadResult::kEndOfStream);
  EXPECT_TRUE(source.stats().error.empty());
  fs::remove_all(dir);
}

TEST(PcapSourceTest, MissingFileAndUnwritablePathGiveClearErrors) {
  try {
    PcapSource source({"no-such-file.pcap", {}});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-file.pcap"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PcapWriter("no-such-dir/out.pcap"), std::runtime_error);
}

TEST(PcapSourceTest, ParserRefusesFramesShorterThanTheirHeadersClaim) {
  const std::vector<std::uint8_t> eth = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0x08, 0x00};
  const std::vector<std::uint8_t> frame = concat(eth, ipv4_udp(2368, 1206));
  Datagram d;
  const char* reason = "";
  // Every prefix of the frame, presented as complete, is refused without reading past it.
  for (std::size_t n = 0; n < frame.size(); ++n) {
    std::vector<std::uint8_t> prefix(frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(parse_captured_frame(DLT_EN10MB, prefix.data(), n, n, d, reason)) << n;
  }
  EXPECT_TRUE(parse_captured_frame(DLT_EN10MB, frame.data(), frame.size(), frame.size(), d, reason));
  EXPECT_FALSE(parse_captured_frame(DLT_EN10MB, frame.data(), frame.size(), frame.size() + 1, d, reason));
  EXPECT_STREQ(reason, "truncated");
}

}  // namespace
}  // namespace motl
