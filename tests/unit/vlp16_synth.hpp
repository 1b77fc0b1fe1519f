#pragma once
// Synthetic VLP-16 packets for tests: a sensor turning at a constant rate, every laser seeing a
// wall at a distance given per laser, encoded with the product's own encoder.

#include <cmath>
#include <cstdint>
#include <vector>

#include "motl/drivers/datagram.hpp"
#include "motl/drivers/vlp16_packet.hpp"

namespace motl::test {

struct SynthSensor {
  double azimuth_cdeg = 0.0;       // of the next block
  double rpm = 600.0;
  double timestamp_us = 1'000'000.0;  // µs past the hour of the next packet
  vlp16::ReturnMode mode = vlp16::ReturnMode::kStrongest;
  std::uint16_t distance = 2500;   // 5 m
  std::uint16_t second_distance = 0;  // dual mode: strongest return when different from `distance`

  double rate_cdeg_per_us() const { return rpm * 36000.0 / 60.0 / 1e6; }

  vlp16::DataPacket next() {
    vlp16::DataPacket p;
    p.return_mode = mode;
    p.timestamp_us = static_cast<std::uint32_t>(std::llround(timestamp_us)) % vlp16::kMicrosPerHour;
    const bool dual = mode == vlp16::ReturnMode::kDual;
    const std::size_t stride = dual ? 2 : 1;
    for (std::size_t b = 0; b < vlp16::kBlocksPerPacket; b += stride) {
      const auto az = static_cast<std::uint16_t>(std::llround(azimuth_cdeg) % 36000);
      for (std::size_t s = 0; s < stride; ++s) {
        p.azimuth_cdeg[b + s] = az;
        for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
          p.distance[b + s][k] = (dual && s == 1 && second_distance != 0) ? second_distance : distance;
          p.reflectivity[b + s][k] = static_cast<std::uint8_t>(10 + k);
        }
      }
      azimuth_cdeg = std::fmod(azimuth_cdeg + rate_cdeg_per_us() * 2.0 * vlp16::kSequenceUs, 36000.0);
    }
    timestamp_us += (dual ? 12 : 24) * vlp16::kSequenceUs;
    return p;
  }

  // Skips `packets` packets, as if the network lost them.
  void skip(int packets) {
    for (int i = 0; i < packets; ++i) next();
  }

  Datagram next_datagram(TimeNs host_ns, std::uint16_t port = vlp16::kDefaultDataPort) {
    Datagram d;
    vlp16::encode_data_packet(next(), d.bytes.data());
    d.size = vlp16::kDataPacketBytes;
    d.dst_port = port;
    d.host_stamp_ns = host_ns;
    return d;
  }
};

}  // namespace motl::test
