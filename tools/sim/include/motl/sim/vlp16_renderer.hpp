#pragma once
// The VLP-16 sensor model: renders a World into data packets (and position packets) with the
// real firing order and timing (VLP-16 manual §8.1, §9.4): 16 lasers 2.304 µs apart, a sequence
// every 55.296 µs, 2 sequences a block, 12 blocks a packet. The head turns at a constant rate
// (rpm), so every laser's ray is cast at its own firing time and azimuth; the block azimuth
// written is that of laser 0 of the block's first sequence, rounded to 0.01°.
//
// Packet bytes are produced only by motl::vlp16::encode_data_packet / encode_position_packet
// (drivers/), never here. Alongside each packet the renderer returns the exact points it emitted
// (before 2 mm / 0.01° quantisation) and what each return hit, for round-trip tests and ground
// truth.
//
// Owned by one thread. Deterministic: the same world, spec, start and seed give the same packets.

#include <array>
#include <cstdint>
#include <vector>

#include "motl/core/time.hpp"
#include "motl/drivers/vlp16_packet.hpp"
#include "motl/sim/rng.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {

// One return written into a packet, in packet order (block, then record).
struct EmittedPoint {
  double x_m = 0.0;  // sensor frame at the firing (REP-103, see motl/core/lidar_point.hpp)
  double y_m = 0.0;
  double z_m = 0.0;
  double distance_m = 0.0;   // before the 2 mm quantisation
  double azimuth_deg = 0.0;  // this laser's true azimuth at its firing, [0, 360)
  TimeNs stamp_ns = 0;       // UTC firing time of this laser
  std::uint8_t laser = 0;
  std::uint8_t block = 0;
  std::uint8_t record = 0;   // 0..31 within the block
  std::uint8_t reflectivity = 0;
  std::uint32_t object_id = kNoObject;
  ObjectClass object_class = ObjectClass::kNone;
  std::uint64_t revolution = 0;
};

// Laser 0 of one firing sequence.
struct SequenceInfo {
  TimeNs stamp_ns = 0;
  double azimuth_deg = 0.0;
  std::uint64_t revolution = 0;
};

struct RenderedPacket {
  std::uint64_t index = 0;  // data packets since the start
  TimeNs stamp_ns = 0;      // UTC time of the first firing of block 0, exact (the packet's
                            // timestamp field holds it truncated to µs past the hour)
  TimeNs send_ns = 0;       // when the sensor sends it: last firing + kSendLatencyNs
  Pose3 sensor_pose;        // world_from_sensor, held for the whole packet
  vlp16::DataPacket packet;
  std::array<std::uint8_t, vlp16::kDataPacketBytes> bytes{};
  std::vector<EmittedPoint> points;
  std::vector<SequenceInfo> sequences;
  // A position packet follows every kPositionEvery data packets.
  bool has_position = false;
  std::array<std::uint8_t, vlp16::kPositionPacketBytes> position_bytes{};
  TimeNs position_send_ns = 0;
};

class Vlp16Renderer {
 public:
  static constexpr TimeNs kSendLatencyNs = 150 * kNsPerUs;
  static constexpr std::uint64_t kPositionEvery = 14;
  static constexpr double kCutAzimuthDeg = 180.0;  // revolutions are cut here, like the driver

  // `start_utc_ns` is sim time 0. Throws std::invalid_argument for rpm outside 300–1200.
  Vlp16Renderer(const World& world, const Vlp16Spec& spec, TimeNs start_utc_ns,
                std::uint64_t seed);

  // Renders the next data packet into `out` (buffers are reused).
  void render(RenderedPacket& out);

  TimeNs packet_period_ns() const { return period_ns_; }
  TimeNs start_utc_ns() const { return start_ns_; }
  TimeNs next_stamp_ns() const { return start_ns_ + static_cast<TimeNs>(next_index_) * period_ns_; }
  const Vlp16Spec& spec() const { return spec_; }
  // Sim seconds of a UTC time.
  double sim_time_s(TimeNs utc_ns) const { return static_cast<double>(utc_ns - start_ns_) * 1e-9; }
  Pose3 sensor_pose(TimeNs utc_ns) const;
  // Unwrapped azimuth of the head (deg) and the revolution a laser-0 firing belongs to.
  double unwrapped_azimuth_deg(TimeNs utc_ns) const;
  std::uint64_t revolution_of(TimeNs utc_ns) const;

 private:
  void fire(RenderedPacket& out, std::size_t block, std::size_t record, TimeNs t_ns,
            const vlp16::LaserTable& table, bool dual);

  const World& world_;
  Vlp16Spec spec_;
  TimeNs start_ns_;
  TimeNs period_ns_;
  double rate_deg_per_ns_;
  double first_revolution_;
  std::uint64_t next_index_ = 0;
  Rng rng_;
  RayCaster caster_;
};

}  // namespace motl::sim
