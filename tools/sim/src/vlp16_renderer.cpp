#include "motl/sim/vlp16_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace motl::sim {
namespace {

using vlp16::ReturnMode;

TimeNs firing_offset_ns(ReturnMode mode, std::size_t block, std::size_t record) {
  // Every offset is a whole number of ns (55 296 and 2 304 ns steps).
  return std::llround(vlp16::firing_offset_us(mode, block, record) * static_cast<double>(kNsPerUs));
}

std::uint8_t to_reflectivity(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

Vlp16Renderer::Vlp16Renderer(const World& world, const Vlp16Spec& spec, TimeNs start_utc_ns,
                             std::uint64_t seed)
    : world_(world),
      spec_(spec),
      start_ns_(start_utc_ns),
      period_ns_(0),
      rate_deg_per_ns_(spec.rpm * 360.0 / 60.0 * 1e-9),
      first_revolution_(std::floor((spec.start_azimuth_deg - kCutAzimuthDeg) / 360.0)),
      rng_(mix_seed(seed, 3)),
      caster_(world) {
  if (!(spec.rpm >= 300.0 && spec.rpm <= 1200.0)) {
    throw std::invalid_argument("VLP-16 rpm must be within 300..1200");
  }
  const std::size_t sequences =
      spec.dual_return ? vlp16::kSequencesPerPacketDual : vlp16::kSequencesPerPacketSingle;
  period_ns_ = std::llround(static_cast<double>(sequences) * vlp16::kSequenceUs * kNsPerUs);
}

double Vlp16Renderer::unwrapped_azimuth_deg(TimeNs utc_ns) const {
  return spec_.start_azimuth_deg + rate_deg_per_ns_ * static_cast<double>(utc_ns - start_ns_);
}

std::uint64_t Vlp16Renderer::revolution_of(TimeNs utc_ns) const {
  const double r = std::floor((unwrapped_azimuth_deg(utc_ns) - kCutAzimuthDeg) / 360.0);
  return static_cast<std::uint64_t>(r - first_revolution_);
}

Pose3 Vlp16Renderer::sensor_pose(TimeNs utc_ns) const {
  return mounted_pose(world_.robot_pose(sim_time_s(utc_ns)), spec_.mount);
}

void Vlp16Renderer::fire(RenderedPacket& out, std::size_t block, std::size_t record, TimeNs t_ns,
                         const vlp16::LaserTable& table, bool dual) {
  const std::size_t laser = record % vlp16::kLasers;
  const double unwrapped = unwrapped_azimuth_deg(t_ns);
  const double azimuth_deg = std::fmod(unwrapped, 360.0);
  const double a = azimuth_deg * kDegToRad;
  const double elev = table.elevation_deg[laser] * kDegToRad;
  // VLP-16 azimuth is clockwise seen from above (motl/core/lidar_point.hpp).
  const Vec3 dir_sensor(std::cos(elev) * std::cos(a), -std::cos(elev) * std::sin(a), std::sin(elev));
  const Vec3 dir_world = out.sensor_pose.rotation * dir_sensor;
  const Hit hit = caster_.cast(out.sensor_pose.translation, dir_world, spec_.max_range_m + 0.5);

  std::uint16_t raw = 0;
  std::uint8_t refl = 0;
  if (hit.object_id != kNoObject) {
    const double range = hit.range_m + spec_.range_noise_m * rng_.normal();
    // Dark, far targets drop out more often (the return falls under the detection threshold).
    const double darkness = 1.0 - std::min(100.0f, hit.reflectivity) / 100.0;
    const double far = range / spec_.max_range_m;
    const double p_drop = spec_.dropout_probability + 0.1 * darkness * far * far;
    if (!rng_.bernoulli(p_drop) && range >= spec_.min_range_m && range <= spec_.max_range_m) {
      raw = static_cast<std::uint16_t>(
          std::clamp(std::lround(range / vlp16::kDistanceUnitM), 1L, 65535L));
      refl = to_reflectivity(hit.reflectivity + spec_.reflectivity_noise * rng_.normal());
      EmittedPoint p;
      const double horizontal = range * std::cos(elev);
      p.x_m = horizontal * std::cos(a);
      p.y_m = -horizontal * std::sin(a);
      p.z_m = range * std::sin(elev);
      p.distance_m = range;
      p.azimuth_deg = azimuth_deg;
      p.stamp_ns = t_ns;
      p.laser = static_cast<std::uint8_t>(laser);
      p.block = static_cast<std::uint8_t>(block);
      p.record = static_cast<std::uint8_t>(record);
      p.reflectivity = refl;
      p.object_id = hit.object_id;
      p.object_class = hit.object_class;
      p.revolution = out.sequences.back().revolution;
      out.points.push_back(p);
    }
  }
  out.packet.distance[block][record] = raw;
  out.packet.reflectivity[block][record] = refl;
  if (dual) {  // single return: last and strongest blocks carry identical data (manual §9.3.2)
    out.packet.distance[block + 1][record] = raw;
    out.packet.reflectivity[block + 1][record] = refl;
  }
}

void Vlp16Renderer::render(RenderedPacket& out) {
  const bool dual = spec_.dual_return;
  const ReturnMode mode = dual ? ReturnMode::kDual : ReturnMode::kStrongest;
  const vlp16::LaserTable& table = *vlp16::laser_table(vlp16::kProductVlp16);
  out.index = next_index_++;
  out.stamp_ns = start_ns_ + static_cast<TimeNs>(out.index) * period_ns_;
  out.points.clear();
  out.sequences.clear();

  // Pose and world are held at the packet's middle (1.3 ms: people move ~2 mm, the robot less).
  const TimeNs mid_ns = out.stamp_ns + period_ns_ / 2;
  out.sensor_pose = sensor_pose(mid_ns);
  // The packet sweeps rate·period (~4.8° at 600 rpm); the wedge adds a margin for rounding.
  const double sweep_deg = rate_deg_per_ns_ * static_cast<double>(period_ns_);
  const double mid_az_deg = unwrapped_azimuth_deg(mid_ns);
  caster_.prepare(sim_time_s(mid_ns), out.sensor_pose, -mid_az_deg * kDegToRad,
                  (0.5 * sweep_deg + 0.5) * kDegToRad);

  out.packet.return_mode = mode;
  out.packet.product_id = vlp16::kProductVlp16;
  out.packet.timestamp_us =
      static_cast<std::uint32_t>((out.stamp_ns % kNsPerHour) / kNsPerUs);
  const std::size_t stride = dual ? 2 : 1;
  for (std::size_t b = 0; b < vlp16::kBlocksPerPacket; b += stride) {
    const TimeNs block_ns = out.stamp_ns + firing_offset_ns(mode, b, 0);
    const double block_az = std::fmod(unwrapped_azimuth_deg(block_ns), 360.0);
    const auto cdeg = static_cast<std::uint16_t>(std::lround(block_az * 100.0) % 36000);
    out.packet.azimuth_cdeg[b] = cdeg;
    if (dual) out.packet.azimuth_cdeg[b + 1] = cdeg;
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
      const TimeNs t_ns = out.stamp_ns + firing_offset_ns(mode, b, k);
      if (k % vlp16::kLasers == 0) {
        out.sequences.push_back({t_ns, std::fmod(unwrapped_azimuth_deg(t_ns), 360.0), revolution_of(t_ns)});
      }
      fire(out, b, k, t_ns, table, dual);
    }
  }
  vlp16::encode_data_packet(out.packet, out.bytes.data());
  out.send_ns = out.stamp_ns + firing_offset_ns(mode, vlp16::kBlocksPerPacket - 1,
                                                vlp16::kRecordsPerBlock - 1) + kSendLatencyNs;

  out.has_position = out.index % kPositionEvery == kPositionEvery - 1;
  if (out.has_position) {
    vlp16::PositionPacket pos;
    pos.timestamp_us = out.packet.timestamp_us;
    pos.pps_status = 2;  // locked: the simulated sensor is synchronised to UTC
    pos.nmea = vlp16::make_gprmc(out.stamp_ns, world_.scene().latitude_deg, world_.scene().longitude_deg);
    vlp16::encode_position_packet(pos, out.position_bytes.data());
    out.position_send_ns = out.send_ns + 20 * kNsPerUs;
  }
}

}  // namespace motl::sim
