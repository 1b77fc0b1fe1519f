#pragma once
// Sends the simulated sensor's datagrams to a host (plain POSIX UDP socket). Owned by one thread.

#include <cstddef>
#include <cstdint>
#include <string>

namespace motl::sim {

class UdpSender {
 public:
  // Resolves `host` (name or IPv4 address). Throws std::runtime_error naming the host.
  UdpSender(const std::string& host, std::uint16_t data_port, std::uint16_t position_port);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  // Returns false when the kernel refused the datagram (counted in failures()).
  bool send_data(const std::uint8_t* bytes, std::size_t size) { return send(bytes, size, data_port_); }
  bool send_position(const std::uint8_t* bytes, std::size_t size) { return send(bytes, size, position_port_); }
  std::uint64_t failures() const { return failures_; }

 private:
  bool send(const std::uint8_t* bytes, std::size_t size, std::uint16_t port);
  int fd_ = -1;
  std::uint32_t address_be_ = 0;
  std::uint16_t data_port_;
  std::uint16_t position_port_;
  std::uint64_t failures_ = 0;
};

}  // namespace motl::sim
