#include "motl/core/revolution_codec.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "binary_codec.hpp"

namespace motl {

using detail::ByteReader;
using detail::ByteWriter;
using detail::crc32;
using detail::FormatError;

namespace {
constexpr std::size_t kPointBytes = 3 * 4 + 3 + 4;
}

void complete_point(LidarPoint& p) {
  const double x = p.x_m, y = p.y_m, z = p.z_m;
  p.distance_m = static_cast<float>(std::sqrt(x * x + y * y + z * z));
  double azimuth = std::atan2(-y, x) * 180.0 / M_PI;
  if (azimuth < 0.0) azimuth += 360.0;
  // In float: just under 360 degrees rounds to 360, which is 0.
  const auto degrees = static_cast<float>(azimuth);
  p.azimuth_deg = degrees >= 360.0f ? 0.0f : degrees;
  p.laser = static_cast<std::uint8_t>(p.ring < 8 ? 2 * p.ring : 2 * (p.ring - 8) + 1);
}

std::vector<std::uint8_t> encode_revolution_file_header() {
  return detail::record_file_header(kRevolutionFileMagic, kRevolutionFileVersion);
}

void check_revolution_file_header(const std::uint8_t* data, std::size_t size) {
  try {
    detail::check_record_file_header(data, size, kRevolutionFileMagic, kRevolutionFileVersion, "revolution");
  } catch (const FormatError& e) {
    throw RevolutionFormatError(e.what());
  }
}

void append_revolution_record(const Revolution& r, std::vector<std::uint8_t>& out) {
  ByteWriter w;
  w.u64(r.index);
  w.i64(r.start_ns);
  w.i64(r.end_ns);
  w.u32(r.packets);
  w.u32(r.lost_packets);
  w.f64(r.completeness);
  w.u32(static_cast<std::uint32_t>(r.points.size()));
  for (const LidarPoint& p : r.points) {
    const TimeNs offset = p.stamp_ns - r.start_ns;
    if (offset < 0 || offset > static_cast<TimeNs>(UINT32_MAX))
      throw std::invalid_argument("a point stamped " + std::to_string(offset) + " ns from its revolution's start");
    w.f32(p.x_m);
    w.f32(p.y_m);
    w.f32(p.z_m);
    w.u8(p.intensity);
    w.u8(p.ring);
    w.u8(static_cast<std::uint8_t>(p.return_kind));
    w.u32(static_cast<std::uint32_t>(offset));
  }
  detail::append_record(w.bytes(), out);
}

std::uint32_t revolution_record_crc(const std::uint8_t* data, std::size_t size) { return crc32(data, size); }

Revolution decode_revolution(const std::uint8_t* data, std::size_t size) {
  try {
    ByteReader r(data, size);
    Revolution rev;
    rev.index = r.u64();
    rev.start_ns = r.i64();
    rev.end_ns = r.i64();
    rev.packets = r.u32();
    rev.lost_packets = r.u32();
    rev.completeness = r.f64();
    if (rev.end_ns < rev.start_ns) throw RevolutionFormatError("a revolution that ends before it starts");
    if (!(rev.completeness >= 0.0 && rev.completeness <= 1.0))
      throw RevolutionFormatError("completeness " + std::to_string(rev.completeness) + " outside 0..1");
    const std::uint32_t n = r.u32();
    if (static_cast<std::uint64_t>(n) * kPointBytes != r.remaining())
      throw RevolutionFormatError(std::to_string(n) + " points in " + std::to_string(r.remaining()) + " bytes");
    rev.points.resize(n);
    for (LidarPoint& p : rev.points) {
      p.x_m = r.f32();
      p.y_m = r.f32();
      p.z_m = r.f32();
      p.intensity = r.u8();
      p.ring = r.u8();
      const std::uint8_t kind = r.u8();
      p.stamp_ns = rev.start_ns + static_cast<TimeNs>(r.u32());
      if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m))
        throw RevolutionFormatError("a point that is not finite");
      if (p.ring > 15) throw RevolutionFormatError("ring " + std::to_string(p.ring) + " (0..15)");
      if (kind > static_cast<std::uint8_t>(ReturnKind::kStrongestAndLast))
        throw RevolutionFormatError("return kind " + std::to_string(kind));
      p.return_kind = static_cast<ReturnKind>(kind);
      complete_point(p);
    }
    return rev;
  } catch (const FormatError& e) {
    throw RevolutionFormatError(e.what());
  }
}

}  // namespace motl
