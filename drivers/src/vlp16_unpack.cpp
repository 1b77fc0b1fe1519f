// Packet -> points: laser tables, firing timing (manual §9.4) and azimuth interpolation (§9.5).

#include <cmath>

#include "motl/drivers/vlp16_packet.hpp"

namespace motl::vlp16 {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kBlockUs = 2.0 * kSequenceUs;  // one block holds two firing sequences

LaserTable make_table(const std::array<float, kLasers>& elevation_deg) {
  LaserTable table;
  table.elevation_deg = elevation_deg;
  for (std::size_t i = 0; i < kLasers; ++i) {
    const double rad = elevation_deg[i] * kDegToRad;
    table.cos_elevation[i] = static_cast<float>(std::cos(rad));
    table.sin_elevation[i] = static_cast<float>(std::sin(rad));
    // Ids alternate bottom half / top half: ring = id/2 for even ids, 8 + id/2 for odd ones.
    table.ring[i] = static_cast<std::uint8_t>(i % 2 == 0 ? i / 2 : kLasers / 2 + i / 2);
  }
  return table;
}

// Manual §A.2 / VLP-16 manual appendix: vertical angle per laser id.
const LaserTable kVlp16Table = make_table(
    {-15.f, 1.f, -13.f, 3.f, -11.f, 5.f, -9.f, 7.f, -7.f, 9.f, -5.f, 11.f, -3.f, 13.f, -1.f, 15.f});
// Puck Hi-Res: ±10° in 1.33° steps, same interleaved id order.
const LaserTable kPuckHiResTable =
    make_table({-10.00f, 0.67f, -8.67f, 2.00f, -7.33f, 3.33f, -6.00f, 4.67f, -4.67f, 6.00f, -3.33f,
                7.33f, -2.00f, 8.67f, -0.67f, 10.00f});

double wrap_cdeg(double azimuth_cdeg) {
  double a = std::fmod(azimuth_cdeg, static_cast<double>(kAzimuthUnitsPerTurn));
  if (a < 0.0) a += kAzimuthUnitsPerTurn;
  return a;
}

// Mean block-to-block azimuth step of the packet, in cdeg per µs.
double azimuth_rate(const DataPacket& packet) {
  const std::size_t stride = packet.return_mode == ReturnMode::kDual ? 2 : 1;
  std::uint32_t total_cdeg = 0;
  std::size_t intervals = 0;
  for (std::size_t b = 0; b + stride < kBlocksPerPacket; b += stride, ++intervals) {
    total_cdeg += (static_cast<std::uint32_t>(packet.azimuth_cdeg[b + stride]) + kAzimuthUnitsPerTurn -
                   packet.azimuth_cdeg[b]) % kAzimuthUnitsPerTurn;
  }
  return static_cast<double>(total_cdeg) / static_cast<double>(intervals) / kBlockUs;
}

void append_point(UnpackedPacket& out, const LaserTable& table, std::uint16_t distance,
                  std::uint8_t reflectivity, std::size_t laser, double azimuth_cdeg, TimeNs stamp_ns,
                  ReturnKind kind) {
  const double distance_m = distance * kDistanceUnitM;
  const double azimuth_rad = azimuth_cdeg * 0.01 * kDegToRad;
  const double horizontal_m = distance_m * table.cos_elevation[laser];
  LidarPoint p;
  p.x_m = static_cast<float>(horizontal_m * std::cos(azimuth_rad));
  p.y_m = static_cast<float>(-horizontal_m * std::sin(azimuth_rad));
  p.z_m = static_cast<float>(distance_m * table.sin_elevation[laser]);
  p.distance_m = static_cast<float>(distance_m);
  p.azimuth_deg = static_cast<float>(azimuth_cdeg * 0.01);
  p.intensity = reflectivity;
  p.laser = static_cast<std::uint8_t>(laser);
  p.ring = table.ring[laser];
  p.return_kind = kind;
  p.stamp_ns = stamp_ns;
  out.points.push_back(p);
}

}  // namespace

const LaserTable* laser_table(std::uint8_t product_id) {
  switch (product_id) {
    case kProductVlp16: return &kVlp16Table;
    case kProductPuckHiRes: return &kPuckHiResTable;
    default: return nullptr;
  }
}

double firing_offset_us(ReturnMode mode, std::size_t block, std::size_t record) {
  // Manual §9.4: dataBlockIndex = 2·block + k/16 (single) or (block − block%2) + k/16 (dual).
  const std::size_t sequence =
      (mode == ReturnMode::kDual ? block - block % 2 : 2 * block) + record / kLasers;
  return kSequenceUs * static_cast<double>(sequence) + kFiringIntervalUs * static_cast<double>(record % kLasers);
}

void unpack(const DataPacket& packet, const LaserTable& table, TimeNs stamp_ns, UnpackedPacket& out) {
  const bool dual = packet.return_mode == ReturnMode::kDual;
  const std::size_t sequence_count = dual ? kSequencesPerPacketDual : kSequencesPerPacketSingle;
  out.stamp_ns = stamp_ns;
  out.duration_ns = std::llround(static_cast<double>(sequence_count) * kSequenceUs * kNsPerUs);
  out.azimuth_rate_cdeg_per_us = azimuth_rate(packet);
  out.sequences.clear();
  out.points.clear();
  const double rate = out.azimuth_rate_cdeg_per_us;
  const ReturnKind single_kind =
      packet.return_mode == ReturnMode::kLast ? ReturnKind::kLast : ReturnKind::kStrongest;

  const std::size_t stride = dual ? 2 : 1;
  for (std::size_t b = 0; b < kBlocksPerPacket; b += stride) {
    const double block_offset_us = firing_offset_us(packet.return_mode, b, 0);
    for (std::size_t half = 0; half < 2; ++half) {  // the block's two firing sequences
      FiringSequence sequence;
      const double sequence_offset_us = static_cast<double>(half) * kSequenceUs;
      sequence.azimuth_cdeg = wrap_cdeg(packet.azimuth_cdeg[b] + rate * sequence_offset_us);
      sequence.stamp_ns = stamp_ns + std::llround((block_offset_us + sequence_offset_us) * kNsPerUs);
      sequence.first_point = static_cast<std::uint32_t>(out.points.size());
      for (std::size_t laser = 0; laser < kLasers; ++laser) {
        const std::size_t k = half * kLasers + laser;
        const double in_block_us = sequence_offset_us + kFiringIntervalUs * static_cast<double>(laser);
        const double azimuth_cdeg = wrap_cdeg(packet.azimuth_cdeg[b] + rate * in_block_us);
        const TimeNs point_ns = stamp_ns + std::llround((block_offset_us + in_block_us) * kNsPerUs);
        if (!dual) {
          if (packet.distance[b][k] != 0) {
            append_point(out, table, packet.distance[b][k], packet.reflectivity[b][k], laser,
                         azimuth_cdeg, point_ns, single_kind);
          }
          continue;
        }
        // Dual (manual §9.3.2): even block = last return, odd block = strongest (or second
        // strongest when the strongest is the last). Identical data means a single return.
        const std::uint16_t last = packet.distance[b][k];
        const std::uint16_t strongest = packet.distance[b + 1][k];
        if (last == strongest && packet.reflectivity[b][k] == packet.reflectivity[b + 1][k]) {
          if (last != 0) {
            append_point(out, table, last, packet.reflectivity[b][k], laser, azimuth_cdeg, point_ns,
                         ReturnKind::kStrongestAndLast);
          }
          continue;
        }
        if (last != 0) {
          append_point(out, table, last, packet.reflectivity[b][k], laser, azimuth_cdeg, point_ns,
                       ReturnKind::kLast);
        }
        if (strongest != 0) {
          append_point(out, table, strongest, packet.reflectivity[b + 1][k], laser, azimuth_cdeg,
                       point_ns, ReturnKind::kStrongest);
        }
      }
      sequence.point_count = static_cast<std::uint32_t>(out.points.size()) - sequence.first_point;
      out.sequences.push_back(sequence);
    }
  }
}

}  // namespace motl::vlp16
