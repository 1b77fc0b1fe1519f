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

}  // namespace
}  // namespace motl::daemon
