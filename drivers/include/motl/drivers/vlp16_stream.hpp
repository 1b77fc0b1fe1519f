#pragma once
// The whole VLP-16 receive path after the transport: datagram -> codec -> clock -> assembler.
// Used by motld, by `motl vlp16-dump` and by the tests, so they all decode the same way.
// Owned by one thread.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "motl/core/clock_sync.hpp"
#include "motl/drivers/datagram.hpp"
#include "motl/drivers/revolution_assembler.hpp"
#include "motl/drivers/vlp16_packet.hpp"

namespace motl::vlp16 {

struct StreamOptions {
  std::uint16_t data_port = kDefaultDataPort;
  std::uint16_t position_port = kDefaultPositionPort;
  AssemblerOptions assembler;
  TimeNs clock_window_ns = 10 * kNsPerS;
};

struct StreamCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t data_packets = 0;      // decoded and assembled
  std::uint64_t position_packets = 0;  // decoded
  std::uint64_t points = 0;
  std::uint64_t other_port = 0;        // neither the data nor the position port
  std::array<std::uint64_t, kDecodeErrorCount> errors{};  // by DecodeError
  AssemblerCounters assembler;
  std::uint8_t product_id = 0;         // of the last decoded data packet, 0 before the first
  std::uint8_t return_mode = 0;
  std::uint8_t pps_status = 0;         // of the last position packet
  std::uint64_t drops() const;         // sum of errors
};

class Stream {
 public:
  explicit Stream(StreamOptions options = {});

  // Decodes one datagram; completed revolutions are appended to `completed`.
  DecodeError add(const Datagram& datagram, std::vector<Revolution>& completed);
  std::optional<Revolution> finish();

  const StreamCounters& counters() const;
  const std::optional<PositionPacket>& last_position() const { return last_position_; }
  // Human-readable detail of the most recent refusal, e.g. the product that was refused.
  const std::string& last_error() const { return last_error_; }

 private:
  StreamOptions options_;
  RevolutionAssembler assembler_;
  CounterUnwrapper unwrapper_;
  OffsetEstimator offset_;
  DataPacket packet_;
  UnpackedPacket unpacked_;
  mutable StreamCounters counters_;
  std::optional<PositionPacket> last_position_;
  std::optional<TimeNs> hour_base_ns_;
  std::string last_error_;
};

}  // namespace motl::vlp16
