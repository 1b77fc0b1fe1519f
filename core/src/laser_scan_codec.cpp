#include "motl/core/laser_scan_codec.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "binary_codec.hpp"

namespace motl {

using detail::ByteReader;
using detail::ByteWriter;
using detail::crc32;
using detail::FormatError;

std::vector<std::uint8_t> encode_laser_scan_file_header() {
  return detail::record_file_header(kLaserScanFileMagic, kLaserScanFileVersion);
}

void check_laser_scan_file_header(const std::uint8_t* data, std::size_t size) {
  try {
    detail::check_record_file_header(data, size, kLaserScanFileMagic, kLaserScanFileVersion, "laser scan");
  } catch (const FormatError& e) {
    throw LaserScanFormatError(e.what());
  }
}

void append_laser_scan_record(const LaserScan& scan, std::vector<std::uint8_t>& out) {
  ByteWriter w;
  w.i64(scan.first_step_ns);
  w.i64(scan.step_period_ns);
  w.f64(scan.first_angle_rad);
  w.f64(scan.angle_increment_rad);
  w.f32(scan.min_range_m);
  w.f32(scan.max_range_m);
  w.u64(scan.sequence);
  w.u32(static_cast<std::uint32_t>(scan.range_m.size()));
  for (const float r : scan.range_m) w.f32(r);
  w.u32(static_cast<std::uint32_t>(scan.intensity.size()));
  for (const float v : scan.intensity) w.f32(v);
  detail::append_record(w.bytes(), out);
}

std::uint32_t laser_scan_record_crc(const std::uint8_t* data, std::size_t size) { return crc32(data, size); }

LaserScan decode_laser_scan(const std::uint8_t* data, std::size_t size) {
  try {
    ByteReader r(data, size);
    LaserScan s;
    s.first_step_ns = r.i64();
    s.step_period_ns = r.i64();
    s.first_angle_rad = r.f64();
    s.angle_increment_rad = r.f64();
    s.min_range_m = r.f32();
    s.max_range_m = r.f32();
    s.sequence = r.u64();
    if (s.step_period_ns < 0 || s.step_period_ns > kNsPerS || !std::isfinite(s.first_angle_rad) ||
        !std::isfinite(s.angle_increment_rad) || s.angle_increment_rad == 0.0 || !(s.min_range_m >= 0.0f) ||
        !(s.max_range_m > s.min_range_m) || !std::isfinite(s.max_range_m))
      throw LaserScanFormatError("a scan's geometry is not usable");
    const std::uint32_t n = r.u32();
    if (static_cast<std::uint64_t>(n) * 4 > r.remaining())
      throw LaserScanFormatError(std::to_string(n) + " ranges in " + std::to_string(r.remaining()) + " bytes");
    s.range_m.resize(n);
    for (float& v : s.range_m) {
      v = r.f32();
      if (!std::isnan(v) && !(v >= s.min_range_m && v <= s.max_range_m))
        throw LaserScanFormatError("a range of " + std::to_string(v) + " m outside the scan's " +
                                   std::to_string(s.min_range_m) + ".." + std::to_string(s.max_range_m) + " m");
    }
    const std::uint32_t m = r.u32();
    if (m != 0 && m != n) throw LaserScanFormatError(std::to_string(m) + " intensities for " + std::to_string(n) + " ranges");
    s.intensity.resize(m);
    for (float& v : s.intensity) v = r.f32();
    if (r.remaining() != 0) throw LaserScanFormatError(std::to_string(r.remaining()) + " bytes after the scan");
    return s;
  } catch (const FormatError& e) {
    throw LaserScanFormatError(e.what());
  }
}

}  // namespace motl
