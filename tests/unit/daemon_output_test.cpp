// Latency percentiles and the JSON output sender (over a real loopback socket).

#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "motl/daemon/json_sender.hpp"
#include "motl/daemon/latency_recorder.hpp"

namespace motl::daemon {
namespace {

TEST(LatencyRecorderTest, ReportsNearestRankPercentilesOverTheWindow) {
  LatencyRecorder r(100);
  EXPECT_EQ(r.summary().count, 0u);
  for (int i = 1; i <= 100; ++i) r.record(i);
  LatencySummary s = r.summary();
  EXPECT_EQ(s.count, 100u);
  EXPECT_DOUBLE_EQ(s.p50_ms, 50.0);
  EXPECT_DOUBLE_EQ(s.p99_ms, 99.0);
  EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
  for (int i = 0; i < 100; ++i) r.record(1.0);  // the window forgets the old samples
  s = r.summary();
  EXPECT_EQ(s.count, 200u);
  EXPECT_DOUBLE_EQ(s.p99_ms, 1.0);
  EXPECT_DOUBLE_EQ(s.max_ms, 1.0);
}

TEST(JsonSenderTest, DeliversDocumentsAndCountsOversize) {
  const int rx = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  ASSERT_EQ(bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  getsockname(rx, reinterpret_cast<sockaddr*>(&a), &len);
  JsonSender sender("127.0.0.1", ntohs(a.sin_port));
  sender.send(R"({"type":"tracks","tracks":[]})");
  sender.send(std::string(JsonSender::kMaxDatagramBytes + 1, ' '));
  pollfd p{rx, POLLIN, 0};
  ASSERT_EQ(poll(&p, 1, 2000), 1);
  char buffer[256] = {};
  const ssize_t n = recv(rx, buffer, sizeof buffer, 0);
  EXPECT_EQ(std::string(buffer, static_cast<std::size_t>(n)), R"({"type":"tracks","tracks":[]})");
  EXPECT_EQ(sender.counters().sent, 1u);
  EXPECT_EQ(sender.counters().oversize, 1u);
  close(rx);
  EXPECT_THROW(JsonSender("localhost", 1), std::runtime_error);
}

// A UDP receiver on loopback; its port.
int bound_receiver(std::uint16_t* port) {
  const int rx = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(rx, reinterpret_cast<sockaddr*>(&a), &len);
  *port = ntohs(a.sin_port);
  return rx;
}

std::string receive(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) != 1) return "";
  char buffer[256] = {};
  const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
  return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "";
}

TEST(JsonSenderTest, ItsTargetChangesWhileItRunsAndAnEmptyAddressStopsIt) {
  std::uint16_t port_a = 0, port_b = 0;
  const int a = bound_receiver(&port_a), b = bound_receiver(&port_b);
  JsonSender sender;  // no target: nothing sent, nothing counted
  EXPECT_FALSE(sender.enabled());
  sender.send("{}");
  EXPECT_EQ(sender.counters().sent + sender.counters().failed, 0u);
  sender.set_target("127.0.0.1", port_a);
  EXPECT_TRUE(sender.enabled());
  sender.send(R"({"to":"a"})");
  EXPECT_EQ(receive(a, 2000), R"({"to":"a"})");
  sender.set_target("127.0.0.1", port_b);
  sender.send(R"({"to":"b"})");
  EXPECT_EQ(receive(b, 2000), R"({"to":"b"})");
  EXPECT_EQ(receive(a, 50), "");
  // A bad address is refused and the target kept.
  EXPECT_THROW(sender.set_target("not-an-address", 1), std::runtime_error);
  sender.send(R"({"to":"b again"})");
  EXPECT_EQ(receive(b, 2000), R"({"to":"b again"})");
  sender.set_target("", 0);
  EXPECT_FALSE(sender.enabled());
  sender.send("{}");
  EXPECT_EQ(receive(b, 50), "");
  EXPECT_EQ(sender.counters().sent, 3u);
  close(a);
  close(b);
}

}  // namespace
}  // namespace motl::daemon
