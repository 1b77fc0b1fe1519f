// UdpSource on real loopback sockets.

#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

#include "motl/drivers/udp_source.hpp"
#include "udp_test_util.hpp"

namespace motl {
namespace {

using std::chrono::milliseconds;

TEST(UdpSourceTest, ReceivesOnEveryPortAndReportsBuffers) {
  UdpSource source({"127.0.0.1", {0, 0}, "", "", 1 << 20});
  const auto ports = source.bound_ports();
  ASSERT_EQ(ports.size(), 2u);
  EXPECT_NE(ports[0], 0);
  test::UdpSender sender;
  std::array<std::uint8_t, 1206> data{};
  data[0] = 0xAB;
  sender.send(ports[0], data.data(), 1206);
  sender.send(ports[1], data.data(), 512);
  Datagram d;
  std::vector<std::uint16_t> got;
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(source.read(d, milliseconds(2000)), ReadResult::kDatagram);
    got.push_back(d.dst_port);
    EXPECT_EQ(d.bytes[0], 0xAB);
    EXPECT_EQ(d.src_ip, 0x7F000001u);
    EXPECT_GT(d.host_stamp_ns, 1'600'000'000LL * kNsPerS);  // a real CLOCK_REALTIME receive time
  }
  std::sort(got.begin(), got.end());
  auto expected = ports;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(got, expected);
  EXPECT_EQ(source.read(d, milliseconds(50)), ReadResult::kTimeout);
  const SourceStats s = source.stats();
  EXPECT_EQ(s.datagrams, 2u);
  EXPECT_EQ(s.rcvbuf_requested, 1 << 20);
  EXPECT_GT(s.rcvbuf_effective, 0);
}

TEST(UdpSourceTest, CountsOversizeDatagramsAsTruncated) {
  UdpSource source({"127.0.0.1", {0}, "", "", 0});
  test::UdpSender sender;
  std::vector<std::uint8_t> big(1500, 1);
  sender.send(source.bound_ports()[0], big.data(), big.size());
  sender.send(source.bound_ports()[0], big.data(), 1206);
  Datagram d;
  ASSERT_EQ(source.read(d, milliseconds(2000)), ReadResult::kDatagram);
  EXPECT_EQ(d.size, 1206);
  EXPECT_EQ(source.stats().truncated, 1u);
}

TEST(UdpSourceTest, SenderFilterDropsOtherHosts) {
  UdpSource source({"0.0.0.0", {0}, "", "127.0.0.2", 0});
  test::UdpSender stranger("127.0.0.1");
  test::UdpSender sensor("127.0.0.2");
  const std::uint8_t byte = 7;
  stranger.send(source.bound_ports()[0], &byte, 1);
  sensor.send(source.bound_ports()[0], &byte, 1);
  Datagram d;
  ASSERT_EQ(source.read(d, milliseconds(2000)), ReadResult::kDatagram);
  EXPECT_EQ(d.src_ip, 0x7F000002u);
  EXPECT_EQ(source.stats().filtered, 1u);
}

// A flood of datagrams the source discards (another host's, an oversize one) must not hold read()
// past its deadline: the caller's heartbeat and stop check come between reads. With 100 of them
// queued, a read whose deadline has passed discards one and returns; it used to drain them all
// first (and under a flood, never return).
TEST(UdpSourceTest, AFloodOfDiscardedDatagramsDoesNotHoldReadPastItsDeadline) {
  UdpSource source({"0.0.0.0", {0}, "", "127.0.0.2", 1 << 20});
  test::UdpSender stranger("127.0.0.1");
  const std::uint8_t byte = 3;
  for (int i = 0; i < 100; ++i) stranger.send(source.bound_ports()[0], &byte, 1);
  Datagram d;
  EXPECT_EQ(source.read(d, milliseconds(0)), ReadResult::kTimeout);
  EXPECT_EQ(source.stats().filtered, 1u);
  // The rest, one read each (the kernel may have dropped some of the 100: they are counted
  // there, not here).
  int reads = 1;
  for (std::uint64_t before = 1;; before = source.stats().filtered) {
    EXPECT_EQ(source.read(d, milliseconds(0)), ReadResult::kTimeout);
    ++reads;
    if (source.stats().filtered == before) break;
  }
  EXPECT_GT(source.stats().filtered, 50u);
  EXPECT_EQ(static_cast<std::uint64_t>(reads), source.stats().filtered + 1);
}

TEST(UdpSourceTest, ReportsKernelDropsFromSoRxqOvfl) {
  UdpSource source({"127.0.0.1", {0}, "", "", 4096});  // tiny buffer: the kernel must drop
  test::UdpSender sender;
  std::array<std::uint8_t, 1206> data{};
  for (int i = 0; i < 200; ++i) sender.send(source.bound_ports()[0], data.data(), data.size());
  Datagram d;
  int received = 0;
  while (source.read(d, milliseconds(200)) == ReadResult::kDatagram) ++received;
  // The drop counter rides on the next datagram queued after the overflow.
  sender.send(source.bound_ports()[0], data.data(), data.size());
  while (source.read(d, milliseconds(200)) == ReadResult::kDatagram) ++received;
  EXPECT_LT(received, 201);
  EXPECT_EQ(source.stats().kernel_drops, static_cast<std::uint64_t>(201 - received));
}

TEST(UdpSourceTest, BadAddressesGiveClearErrors) {
  EXPECT_THROW(UdpSource({"not-an-ip", {0}, "", "", 0}), std::runtime_error);
  EXPECT_THROW(UdpSource({"127.0.0.1", {0}, "10.0.0.1", "", 0}), std::runtime_error);  // not multicast
  try {
    UdpSource source({"192.0.2.1", {0}, "", "", 0});  // TEST-NET-1: not an address of this host
    ADD_FAILURE() << "bound an address this host does not have";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("192.0.2.1"), std::string::npos) << e.what();
  }
}

// Two daemons on one unicast port: the second must fail loudly, not share the port and leave the
// first receiving nothing.
TEST(UdpSourceTest, APortAlreadyInUseIsRefusedNamingIt) {
  UdpSource first({"127.0.0.1", {0}, "", "", 0});
  const std::uint16_t port = first.bound_ports().at(0);
  for (const char* address : {"127.0.0.1", "0.0.0.0"}) {
    try {
      UdpSource second({address, {port}, "", "", 0});
      ADD_FAILURE() << "a second source bound " << address << ":" << port;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(address) + ":" + std::to_string(port)), std::string::npos)
          << e.what();
    }
  }
}

// Multicast is the one case where sharing a port is wanted (several receivers of one group).
TEST(UdpSourceTest, MulticastSourcesShareTheirPort) {
  std::unique_ptr<UdpSource> first;
  try {
    first = std::make_unique<UdpSource>(UdpSourceOptions{"0.0.0.0", {0}, "239.255.0.1", "", 0});
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "no multicast here: " << e.what();
  }
  const std::uint16_t port = first->bound_ports().at(0);
  EXPECT_NO_THROW(UdpSource({"0.0.0.0", {port}, "239.255.0.1", "", 0}));
}

}  // namespace
}  // namespace motl
