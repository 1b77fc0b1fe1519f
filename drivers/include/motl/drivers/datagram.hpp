#pragma once
// A UDP datagram as every transport delivers it, and the one interface that live sockets and
// recordings share (in the spirit of ouster-sdk's packet sources).

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "motl/core/time.hpp"

namespace motl {

// Fixed-size so a queue of them is a preallocated ring. Trivially copyable.
struct Datagram {
  static constexpr std::size_t kCapacity = 1206;  // the largest payload any MOTL sensor sends
  TimeNs host_stamp_ns = 0;  // receive time (live: CLOCK_REALTIME; pcap: the record's time)
  std::uint32_t src_ip = 0;  // IPv4, host byte order
  std::uint16_t src_port = 0;
  std::uint16_t dst_port = 0;
  std::uint16_t size = 0;
  std::array<std::uint8_t, kCapacity> bytes;
};

enum class ReadResult { kDatagram, kTimeout, kEndOfStream };

// Counters of a source. Drops here happen before any decoding.
struct SourceStats {
  std::uint64_t datagrams = 0;     // delivered by read()
  std::uint64_t truncated = 0;     // larger than Datagram::kCapacity (MSG_TRUNC) or pcap caplen < len
  std::uint64_t malformed = 0;     // pcap records whose link/IPv4/UDP headers do not parse
  std::uint64_t filtered = 0;      // other protocols, ports or senders
  std::uint64_t kernel_drops = 0;  // SO_RXQ_OVFL, cumulative
  std::int64_t rcvbuf_requested = 0;
  std::int64_t rcvbuf_effective = 0;
  std::string error;               // why a file source ended early, empty if it did not
};

// Thread-compatible: one thread calls read(); stats() may be called from any thread.
class DatagramSource {
 public:
  virtual ~DatagramSource() = default;
  // Waits up to `timeout` for the next accepted datagram.
  virtual ReadResult read(Datagram& out, std::chrono::milliseconds timeout) = 0;
  virtual SourceStats stats() const = 0;
};

}  // namespace motl
