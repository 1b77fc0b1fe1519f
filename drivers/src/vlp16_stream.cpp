#include "motl/drivers/vlp16_stream.hpp"

#include <cstdio>
#include <numeric>

namespace motl::vlp16 {

std::uint64_t StreamCounters::drops() const {
  return std::accumulate(errors.begin(), errors.end(), std::uint64_t{0});
}

Stream::Stream(StreamOptions options)
    : options_(options),
      assembler_(options.assembler),
      unwrapper_(kMicrosPerHour),
      offset_(options.clock_window_ns) {}

const StreamCounters& Stream::counters() const {
  counters_.assembler = assembler_.counters();
  return counters_;
}

DecodeError Stream::add(const Datagram& datagram, std::vector<Revolution>& completed) {
  ++counters_.datagrams;
  const bool any_port = options_.data_port == 0;
  const bool is_data = any_port ? datagram.size == kDataPacketBytes : datagram.dst_port == options_.data_port;
  const bool is_position = any_port ? datagram.size == kPositionPacketBytes
                                    : options_.position_port != 0 && datagram.dst_port == options_.position_port;
  DecodeError error = DecodeError::kNone;
  if (is_data) {
    error = decode_data_packet(datagram.bytes.data(), datagram.size, packet_);
    if (error == DecodeError::kNone) {
      // Sensor time: µs past the hour, placed in the host's hour once, then unwrapped so the
      // sensor timeline stays continuous across the top of the hour (ARCHITECTURE.md "Time").
      if (!hour_base_ns_) {
        hour_base_ns_ = resolve_hour(packet_.timestamp_us, datagram.host_stamp_ns) -
                        static_cast<TimeNs>(packet_.timestamp_us) * kNsPerUs;
      }
      const TimeNs sensor_ns = *hour_base_ns_ + unwrapper_.unwrap(packet_.timestamp_us) * kNsPerUs;
      const TimeNs stamp_ns = sensor_ns + offset_.update(sensor_ns, datagram.host_stamp_ns);
      unpack(packet_, *laser_table(packet_.product_id), stamp_ns, unpacked_);
      unpacked_.sensor_ns = sensor_ns;
      assembler_.add(unpacked_, completed);
      ++counters_.data_packets;
      counters_.points += unpacked_.points.size();
      counters_.product_id = packet_.product_id;
      counters_.return_mode = static_cast<std::uint8_t>(packet_.return_mode);
    } else if (error == DecodeError::kUnsupportedProduct) {
      const std::uint8_t id = datagram.bytes[kProductIdOffset];
      char text[160];
      std::snprintf(text, sizeof text,
                    "product id 0x%02X (%s) is not a VLP-16-family sensor; its packets are refused, "
                    "not decoded with the VLP-16 table",
                    id, product_name(id));
      last_error_ = text;
    }
  } else if (is_position) {
    PositionPacket position;
    error = decode_position_packet(datagram.bytes.data(), datagram.size, position);
    if (error == DecodeError::kNone) {
      ++counters_.position_packets;
      counters_.pps_status = position.pps_status;
      last_position_ = std::move(position);
    }
  } else {
    ++counters_.other_port;
    return DecodeError::kNone;
  }
  if (error != DecodeError::kNone) {
    ++counters_.errors[static_cast<std::size_t>(error)];
    if (error != DecodeError::kUnsupportedProduct) {
      last_error_ = std::string(is_data ? "data" : "position") + " packet refused: " + to_string(error);
    }
  }
  return error;
}

std::optional<Revolution> Stream::finish() {
  std::optional<Revolution> last = assembler_.flush();
  counters_.assembler = assembler_.counters();
  return last;
}

}  // namespace motl::vlp16
