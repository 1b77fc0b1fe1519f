#pragma once
// The whole VLP-16 receive path after the transport: datagram -> codec -> clock -> assembler.
// Used by motld, by `motl vlp16-dump` and by the tests, so they all decode the same way.
// Owned by one thread.
//
// Clock steps: a VLP-16 that reboots restarts its µs-past-the-hour counter, and a recording
// replayed a second time into a running motld steps back by the recording's length. Without care
// every packet would then be older than the newest seen and dropped as reordered until the new
// timeline caught up with the old one (up to half an hour). So each packet's sensor time is
// compared with the timeline: a packet more than `clock_step_tolerance_ns` behind the previous
// packet, or ahead of the prediction (the previous packet's sensor time plus the host time
// elapsed since, times the sensor clock's rate against the host's as measured: 1 live, 10 in a
// replay at 10x, where a receiver that fell behind and lost 0.2 s of host time's packets skips 2 s
// of sensor time and is no clock step), is dropped and counted as DecodeError::kOffTimeline. A packet behind the
// prediction but not behind its predecessor is a late delivery (a stalled sender, then a burst),
// not a step. When `clock_reset_packets` consecutive packets agree on a
// new timeline (sustained: one corrupt timestamp never resets anything), the hour placement, the
// unwrapper, the offset estimator and the assembler start afresh from that packet (counted as a
// clock reset; the revolution in progress on the old timeline is discarded and counted).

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
  TimeNs clock_step_tolerance_ns = 1 * kNsPerS;  // deviation from the timeline that is a step
  std::uint32_t clock_reset_packets = 50;         // consecutive packets on a new timeline (~70 ms)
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
  std::uint64_t clock_resets = 0;           // new timelines adopted (sensor reboot, replay restart)
  std::uint64_t discarded_revolutions = 0;  // partial revolutions of an abandoned timeline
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
  // Host-timeline stamp of the last data packet assembled (0 before the first).
  TimeNs last_data_stamp_ns() const { return last_data_stamp_ns_; }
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
  TimeNs last_data_stamp_ns_ = 0;
  // Sensor time of a data packet on the current timeline; false for a discontinuity (dropped).
  bool place_on_timeline(const Datagram& datagram, TimeNs& sensor_ns);
  TimeNs sensor_time(std::uint32_t timestamp_us, TimeNs host_ns);
  void reset_timeline();

  std::optional<TimeNs> hour_base_ns_;
  std::optional<TimeNs> last_sensor_ns_;  // of the last packet on the timeline
  TimeNs last_host_ns_ = 0;
  std::optional<TimeNs> candidate_offset_ns_;  // host - sensor of the new timeline being confirmed
  std::uint32_t candidate_packets_ = 0;
  DataTimeline pace_;  // sensor time against host time on the current timeline: its rate()
  std::string last_error_;
};

}  // namespace motl::vlp16
