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

namespace {
constexpr std::uint64_t kTargetSet = 1ULL << 48;
}  // namespace

JsonSender::JsonSender() {
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open the output UDP socket: ") + std::strerror(errno));
}

JsonSender::JsonSender(const std::string& address, std::uint16_t port) : JsonSender() {
  try {
    set_target(address, port);
  } catch (...) {
    close(fd_);
    fd_ = -1;
    throw;
  }
}

void JsonSender::set_target(const std::string& address, std::uint16_t port) {
  if (address.empty()) {
    target_.store(0, std::memory_order_relaxed);
    return;
  }
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) {
    throw std::runtime_error("output address '" + address + "' is not an IPv4 address");
  }
  target_.store(kTargetSet | (static_cast<std::uint64_t>(a.s_addr) << 16) | port, std::memory_order_relaxed);
}

JsonSender::~JsonSender() {
  if (fd_ >= 0) close(fd_);
}

void JsonSender::send(const std::string& json) {
  const std::uint64_t target = target_.load(std::memory_order_relaxed);
  if (target == 0) return;
  if (json.size() > kMaxDatagramBytes) {
    oversize_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(target & 0xFFFF));
  to.sin_addr.s_addr = static_cast<std::uint32_t>((target >> 16) & 0xFFFFFFFFULL);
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
