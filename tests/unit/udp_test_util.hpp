#pragma once
// A plain POSIX UDP sender for tests that need a real socket on the other side.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace motl::test {

class UdpSender {
 public:
  explicit UdpSender(const char* bind_ip = "127.0.0.1") : fd_(socket(AF_INET, SOCK_DGRAM, 0)) {
    if (fd_ < 0) throw std::runtime_error("socket failed");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    inet_pton(AF_INET, bind_ip, &a.sin_addr);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error(std::string("bind ") + bind_ip);
  }
  ~UdpSender() { close(fd_); }
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  void send(std::uint16_t port, const void* data, std::size_t size, const char* ip = "127.0.0.1") {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    inet_pton(AF_INET, ip, &to.sin_addr);
    if (sendto(fd_, data, size, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) != static_cast<ssize_t>(size)) {
      throw std::runtime_error("sendto failed");
    }
  }

 private:
  int fd_;
};

}  // namespace motl::test
