#include "motl/daemon/status_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <string>

#include <gtest/gtest.h>

#include "motl/daemon/status_report.hpp"

namespace motl::daemon {
namespace {

int connect_to(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  return fd;
}

// Sends `request` on a fresh connection and reads the response until the server closes it.
std::string exchange(std::uint16_t port, const std::string& request) {
  const int fd = connect_to(port);
  if (fd < 0) return "connect failed";
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
    ::close(fd);
    return "send failed";
  }
  std::string response;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return response;
}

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
