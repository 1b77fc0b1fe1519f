#include "motl/drivers/vlp16_stream.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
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
    // Sensor time: µs past the hour, placed in the host's hour once, then unwrapped so the
    // sensor timeline stays continuous across the top of the hour (ARCHITECTURE.md "Time").
    TimeNs sensor_ns = 0;
    if (error == DecodeError::kNone && !place_on_timeline(datagram, sensor_ns)) error = DecodeError::kOffTimeline;
    if (error == DecodeError::kNone) {
      const TimeNs stamp_ns = sensor_ns + offset_.update(sensor_ns, datagram.host_stamp_ns);
      last_data_stamp_ns_ = stamp_ns;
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
      if (error != DecodeError::kOffTimeline)
        last_error_ = std::string(is_data ? "data" : "position") + " packet refused: " + to_string(error);
    }
  }
  return error;
}

TimeNs Stream::sensor_time(std::uint32_t timestamp_us, TimeNs host_ns) {
  if (!hour_base_ns_) {
    hour_base_ns_ = resolve_hour(timestamp_us, host_ns) - static_cast<TimeNs>(timestamp_us) * kNsPerUs;
  }
  return *hour_base_ns_ + unwrapper_.unwrap(timestamp_us) * kNsPerUs;
}

void Stream::reset_timeline() {
  hour_base_ns_.reset();
  unwrapper_.reset();
  offset_.reset();
  last_sensor_ns_.reset();
  candidate_offset_ns_.reset();
  candidate_packets_ = 0;
  pace_ = DataTimeline();
  const std::uint64_t revolutions_before = assembler_.counters().revolutions;
  if (assembler_.flush()) ++counters_.discarded_revolutions;
  // A fresh assembler (no "reordered" against the old timeline); its counters carry on.
  AssemblerCounters carried = assembler_.counters();
  carried.revolutions = revolutions_before;
  assembler_ = RevolutionAssembler(options_.assembler, carried);
}

bool Stream::place_on_timeline(const Datagram& datagram, TimeNs& sensor_ns) {
  const TimeNs host_ns = datagram.host_stamp_ns;
  if (last_sensor_ns_) {
    // Where the timeline puts this packet, measured in the units of the placement so far (µs past
    // an hour base): the previous packet's sensor time plus the host time elapsed since.
    const TimeNs raw_ns = *hour_base_ns_ + static_cast<TimeNs>(packet_.timestamp_us) * kNsPerUs;
    // The counter wraps every hour: compare modulo the hour.
    constexpr TimeNs kHourNs = static_cast<TimeNs>(kMicrosPerHour) * kNsPerUs;
    // (Bounded: a recording's host stamps may lie years apart.)
    const double advance_ns = pace_.rate() * static_cast<double>(host_ns - last_host_ns_);
    const TimeNs predicted_ns = *last_sensor_ns_ + static_cast<TimeNs>(std::clamp(
                                                       advance_ns, -static_cast<double>(kHourNs), static_cast<double>(kHourNs)));
    const auto signed_mod_hour = [](TimeNs d) {
      d %= kHourNs;
      if (d > kHourNs / 2) d -= kHourNs;
      if (d < -kHourNs / 2) d += kHourNs;
      return d;
    };
    const TimeNs deviation_ns = signed_mod_hour(raw_ns - predicted_ns);
    // Behind the prediction but not behind the previous packet is a late delivery (a stalled
    // sender or network, then a burst): the sensor clock did not step, the timeline holds.
    const bool stepped_back = signed_mod_hour(raw_ns - *last_sensor_ns_) < -options_.clock_step_tolerance_ns;
    const bool stepped_forward = deviation_ns > options_.clock_step_tolerance_ns;
    if (stepped_back || stepped_forward) {
      const TimeNs offset_ns = host_ns - static_cast<TimeNs>(packet_.timestamp_us) * kNsPerUs;
      if (candidate_offset_ns_ && std::abs(offset_ns - *candidate_offset_ns_) <= options_.clock_step_tolerance_ns) {
        ++candidate_packets_;
      } else {
        candidate_offset_ns_ = offset_ns;
        candidate_packets_ = 1;
      }
      if (candidate_packets_ < options_.clock_reset_packets) return false;
      char text[160];
      std::snprintf(text, sizeof text,
                    "sensor clock stepped %s by %.3f s (sensor reboot or a recording restarted): time mapping "
                    "and revolution assembly restarted",
                    deviation_ns < 0 ? "back" : "forward", static_cast<double>(std::abs(deviation_ns)) / 1e9);
      last_error_ = text;
      ++counters_.clock_resets;
      reset_timeline();
    } else {
      candidate_offset_ns_.reset();
      candidate_packets_ = 0;
    }
  }
  sensor_ns = sensor_time(packet_.timestamp_us, host_ns);
  // A packet slightly behind (reordered) does not move the timeline back.
  if (!last_sensor_ns_ || sensor_ns > *last_sensor_ns_) {
    last_sensor_ns_ = sensor_ns;
    last_host_ns_ = host_ns;
    pace_.observe(sensor_ns, host_ns, host_ns);
  }
  return true;
}

std::optional<Revolution> Stream::finish() {
  std::optional<Revolution> last = assembler_.flush();
  counters_.assembler = assembler_.counters();
  return last;
}

}  // namespace motl::vlp16
