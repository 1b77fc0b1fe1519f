#pragma once
// Sends JSON documents as UDP datagrams (the track and detection output, README "Output").
// Never blocks: a datagram the socket cannot take now is dropped and counted.
//
// Thread-safety: send() from one thread; counters() from any thread.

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
  ~JsonSender();
  JsonSender(const JsonSender&) = delete;
  JsonSender& operator=(const JsonSender&) = delete;

  void send(const std::string& json);
  JsonSenderCounters counters() const;

 private:
  int fd_ = -1;
  std::uint32_t address_ = 0;
  std::uint16_t port_ = 0;
  std::atomic<std::uint64_t> sent_{0}, failed_{0}, oversize_{0};
};

}  // namespace motl::daemon
