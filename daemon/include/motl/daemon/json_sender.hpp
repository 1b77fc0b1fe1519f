#pragma once
// Sends JSON documents as UDP datagrams (the track and detection output, README "Output").
// Never blocks: a datagram the socket cannot take now is dropped and counted. The target can
// change while it runs (a live reload): set_target() from any thread.
//
// Thread-safety: send() from one thread; set_target(), enabled() and counters() from any thread.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace motl::daemon {

struct JsonSenderCounters {
  std::uint64_t sent = 0;
  std::uint64_t failed = 0;     // the kernel refused (no route, buffer full, ...)
  std::uint64_t oversize = 0;   // larger than one UDP datagram (65,507 bytes), not sent
};

class JsonSender {
 public:
  static constexpr std::size_t kMaxDatagramBytes = 65507;

  // Throws std::runtime_error naming the address when it is not a valid IPv4 host:port.
  JsonSender(const std::string& address, std::uint16_t port);
  JsonSender();  // no target yet: send() does nothing until set_target()
  ~JsonSender();
  JsonSender(const JsonSender&) = delete;
  JsonSender& operator=(const JsonSender&) = delete;

  void send(const std::string& json);
  JsonSenderCounters counters() const;
  // An empty address stops the output. Throws std::runtime_error (target unchanged) when the
  // address is not IPv4.
  void set_target(const std::string& address, std::uint16_t port);
  bool enabled() const { return target_.load(std::memory_order_relaxed) != 0; }

 private:
  int fd_ = -1;
  // IPv4 address (network order) << 16 | port, and bit 48 when set; 0 = no target.
  std::atomic<std::uint64_t> target_{0};
  std::atomic<std::uint64_t> sent_{0}, failed_{0}, oversize_{0};
};

}  // namespace motl::daemon
