#include "motl/daemon/status_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "motl/daemon/http_request.hpp"
#include "motl/daemon/status_report.hpp"
#include "loopback_client.hpp"

namespace motl::daemon {
namespace {

using test::connect_to;
using test::exchange;

std::string body_of(const std::string& response) {
  const std::size_t end = response.find("\r\n\r\n");
  return end == std::string::npos ? "" : response.substr(end + 4);
}

class StatusServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<StatusServer>(StatusServerOptions{"127.0.0.1", 0, std::chrono::milliseconds(500)},
                                             [this] {
                                               ++calls_;
                                               return std::string("{\"ok\":true}\n");
                                             });
    server_->start();
  }
  std::unique_ptr<StatusServer> server_;
  std::atomic<int> calls_{0};
};

TEST_F(StatusServerTest, AnswersGetStatusWithTheHandlersJson) {
  ASSERT_NE(server_->port(), 0);
  const std::string r = exchange(server_->port(), "GET /status HTTP/1.1\r\nHost: localhost\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r;
  EXPECT_NE(r.find("Content-Type: application/json\r\n"), std::string::npos) << r;
  EXPECT_NE(r.find("Content-Length: 12\r\n"), std::string::npos) << r;
  EXPECT_NE(r.find("Connection: close\r\n"), std::string::npos) << r;
  EXPECT_EQ(body_of(r), "{\"ok\":true}\n");
  EXPECT_EQ(calls_.load(), 1);
}

TEST_F(StatusServerTest, IgnoresTheQueryString) {
  const std::string r = exchange(server_->port(), "GET /status?pretty=1 HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r;
}

TEST_F(StatusServerTest, AnswersOtherPathsWith404) {
  const std::string r = exchange(server_->port(), "GET /metrics HTTP/1.1\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 404 Not Found\r\n", 0), 0u) << r;
  EXPECT_EQ(calls_.load(), 0);
}

TEST_F(StatusServerTest, AnswersOtherMethodsWith405) {
  const std::string r = exchange(server_->port(), "POST /status HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 405 Method Not Allowed\r\n", 0), 0u) << r;
  EXPECT_NE(r.find("Allow: GET\r\n"), std::string::npos) << r;
}

TEST_F(StatusServerTest, AnswersGarbageWith400) {
  const std::string r = exchange(server_->port(), "hello\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 400 Bad Request\r\n", 0), 0u) << r;
}

TEST_F(StatusServerTest, RefusesAnOversizedHeader) {
  const std::string r = exchange(server_->port(), "GET /status HTTP/1.1\r\nX: " + std::string(10000, 'a') + "\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 431", 0), 0u) << r.substr(0, 80);
}

TEST_F(StatusServerTest, ASilentClientDoesNotBlockOthers) {
  const int silent = connect_to(server_->port());
  ASSERT_GE(silent, 0);
  const std::string r = exchange(server_->port(), "GET /status HTTP/1.1\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r;
  // The silent client is closed at its deadline: recv returns end of stream, not a timeout.
  char byte = 0;
  EXPECT_EQ(::recv(silent, &byte, 1, 0), 0);
  ::close(silent);
}

TEST_F(StatusServerTest, StopsAndReleasesThePort) {
  const std::uint16_t port = server_->port();
  server_->stop();
  server_->stop();  // idempotent
  EXPECT_EQ(connect_to(port), -1);
}

// Reads what the server sends until it closes the connection (or 5 s pass).
std::string read_all(int fd) {
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) response.append(buffer, static_cast<std::size_t>(n));
  return response;
}

template <typename F>
bool eventually(F condition) {
  for (int i = 0; i < 500; ++i) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// 3,000 idle connections once took motld to its descriptor limit: now at most max_connections
// are open, the rest are answered 503 at once, and the operator gets in once the idle ones time out.
TEST(StatusServerLimitsTest, ConnectionsBeyondTheCapAreAnswered503AndTheCapFrees) {
  StatusServerOptions o{"127.0.0.1", 0, std::chrono::milliseconds(1500)};
  o.max_connections = 4;
  StatusServer server(o, [] { return std::string("{}\n"); });
  server.start();
  std::vector<int> idle;
  for (int i = 0; i < 4; ++i) idle.push_back(connect_to(server.port()));
  ASSERT_TRUE(eventually([&] { return server.stats().connections == 4; }));
  for (int i = 0; i < 20; ++i) {
    const std::string r = exchange(server.port(), "GET /status HTTP/1.1\r\n\r\n");
    ASSERT_EQ(r.rfind("HTTP/1.1 503 Service Unavailable\r\n", 0), 0u) << r;
  }
  EXPECT_EQ(server.stats().refused, 20U);
  EXPECT_EQ(server.stats().connections, 4U);
  for (const int fd : idle) EXPECT_EQ(read_all(fd), "");  // closed at their deadline, unanswered
  for (const int fd : idle) ::close(fd);
  ASSERT_TRUE(eventually([&] { return server.stats().connections == 0; }));
  EXPECT_EQ(server.stats().timed_out, 4U);
  const std::string r = exchange(server.port(), "GET /status HTTP/1.1\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r;
}

// Slowloris: a client that sends its request a byte at a time is closed at its deadline however
// long it keeps sending.
TEST(StatusServerLimitsTest, ASlowClientIsClosedAtItsDeadline) {
  StatusServer server(StatusServerOptions{"127.0.0.1", 0, std::chrono::milliseconds(300)}, [] { return std::string("{}\n"); });
  server.start();
  const int fd = connect_to(server.port());
  ASSERT_GE(fd, 0);
  const std::string request = "GET /status HTTP/1.1\r\nX-Padding: " + std::string(200, 'a') + "\r\n\r\n";
  std::size_t sent = 0;
  for (; sent < request.size(); ++sent) {
    if (::send(fd, request.data() + sent, 1, MSG_NOSIGNAL) != 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_LT(sent, request.size());  // refused before the end: 300 ms < 240 bytes x 20 ms
  EXPECT_EQ(read_all(fd), "");
  ::close(fd);
  EXPECT_EQ(server.stats().timed_out, 1U);
}

// Out of file descriptors: accept fails with EMFILE while the connection waits in the backlog.
// A retry at once would spin (43 % CPU seen); the back-off bounds the failures, and the waiting
// client is served once descriptors are free again.
TEST(StatusServerLimitsTest, AcceptFailuresBackOffAndRecover) {
  StatusServer server(StatusServerOptions{"127.0.0.1", 0, std::chrono::milliseconds(5000)}, [] { return std::string("{}\n"); });
  server.start();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
  // No descriptor left above the ones open now (the client's included).
  int highest = fd;
  for (int probe = fd + 1; probe < fd + 64; ++probe)
    if (::fcntl(probe, F_GETFD) != -1) highest = probe;
  rlimit tight = saved;
  tight.rlim_cur = static_cast<rlim_t>(highest + 1);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &tight), 0);
  std::vector<int> fillers;  // the holes below the limit, so that no descriptor is left at all
  for (int f; (f = ::open("/dev/null", O_RDONLY | O_CLOEXEC)) >= 0;) fillers.push_back(f);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(server.port());
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const int connected = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::uint64_t failures = server.stats().accept_errors;
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &saved), 0);
  for (const int f : fillers) ::close(f);
  ASSERT_EQ(connected, 0);
  EXPECT_GE(failures, 1U);
  // 10 ms doubling to 1 s: at most ~8 tries in a second (fewer on a busy machine); a tight loop
  // made hundreds of thousands.
  EXPECT_LE(failures, 12U);
  const std::string request = "GET /status HTTP/1.1\r\n\r\n";
  ASSERT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL), static_cast<ssize_t>(request.size()));
  const std::string r = read_all(fd);
  ::close(fd);
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r;
}

TEST(HttpRouteTest, RoutesRequestHeadsLikeTheServer) {
  EXPECT_EQ(route_request("GET /status HTTP/1.1\r\nHost: x\r\n\r\n"), HttpRoute::kStatus);
  EXPECT_EQ(route_request("GET /status?pretty=1 HTTP/1.0\r\n\r\n"), HttpRoute::kStatus);
  EXPECT_EQ(route_request("GET /metrics HTTP/1.1\r\n\r\n"), HttpRoute::kNotFound);
  EXPECT_EQ(route_request("POST /status HTTP/1.1\r\nContent-Length: 0\r\n\r\n"), HttpRoute::kMethodNotAllowed);
  EXPECT_EQ(route_request("hello\r\n\r\n"), HttpRoute::kBadRequest);
  EXPECT_EQ(route_request("GET /status HTTP/1.1\r\nHost"), HttpRoute::kIncomplete);
  EXPECT_EQ(route_request("GET /status HTTP/1.1\r\nX: " + std::string(10000, 'a') + "\r\n\r\n"),
            HttpRoute::kHeaderTooLarge);
}

TEST(StatusServerBindTest, ABadAddressIsAClearError) {
  EXPECT_THROW(StatusServer(StatusServerOptions{"not-an-address", 0}, [] { return std::string(); }),
               std::runtime_error);
}

TEST(StatusJsonTest, HoldsEveryCounterOfTheSnapshot) {
  Vlp16Snapshot s;
  s.source.datagrams = 1000;
  s.source.kernel_drops = 3;
  s.source.truncated = 2;
  s.queue_full = 4;
  s.stream.datagrams = 1000;
  s.stream.data_packets = 950;
  s.stream.position_packets = 40;
  s.stream.assembler.revolutions = 12;
  s.stream.errors[static_cast<std::size_t>(vlp16::DecodeError::kWrongSize)] = 5;
  s.stream.product_id = vlp16::kProductVlp16;
  s.stream.return_mode = static_cast<std::uint8_t>(vlp16::ReturnMode::kStrongest);
  s.stream.pps_status = 2;
  s.last_error = "a \"quoted\" detail";
  const std::string j = status_json(DaemonInfo{"1.2.3", 2368, 8308, 9468}, 1.5, 10.0, s);
  for (const char* field :
       {"\"uptime_s\":1.500", "\"datagrams\":1000", "\"data_packets\":950", "\"position_packets\":40",
        "\"revolutions\":12", "\"revolution_rate_hz\":10.000", "\"kernel_drops\":3", "\"truncated\":2",
        "\"queue_full\":4", "\"wrong_size\":5", "\"total\":11", "\"product\":\"VLP-16\"",
        "\"return_mode\":\"strongest\"", "\"pps_status\":\"locked\"", "\"lost_packets\":0", "\"reordered\":0",
        "\"rcvbuf_effective\":0", "\"queue_depth\":0", "\"last_revolution\":{\"completeness\":",
        "\"last_error\":\"a \\\"quoted\\\" detail\"", "\"port\":2368", "\"position_port\":8308"}) {
    EXPECT_NE(j.find(field), std::string::npos) << field << " in " << j;
  }
  EXPECT_EQ(total_drops(s), 11u);
}

}  // namespace
}  // namespace motl::daemon
