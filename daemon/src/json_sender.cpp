#include "motl/daemon/json_sender.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace motl::daemon {

JsonSender::JsonSender(const std::string& address, std::uint16_t port) : port_(port) {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) {
    throw std::runtime_error("output address '" + address + "' is not an IPv4 address");
  }
  address_ = a.s_addr;
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open the output UDP socket: ") + std::strerror(errno));
}

JsonSender::~JsonSender() {
  if (fd_ >= 0) close(fd_);
}

void JsonSender::send(const std::string& json) {
  if (json.size() > kMaxDatagramBytes) {
    oversize_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port_);
  to.sin_addr.s_addr = address_;
  const ssize_t n = sendto(fd_, json.data(), json.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n == static_cast<ssize_t>(json.size())) {
    sent_.fetch_add(1, std::memory_order_relaxed);
  } else {
    failed_.fetch_add(1, std::memory_order_relaxed);
  }
}

JsonSenderCounters JsonSender::counters() const {
  return {sent_.load(std::memory_order_relaxed), failed_.load(std::memory_order_relaxed),
          oversize_.load(std::memory_order_relaxed)};
}

}  // namespace motl::daemon
