#pragma once
// laser_scans.bin (tools/sim/FORMATS.md): 2D LiDAR scans that did not come as SCIP bytes (a ROS
// bag's sensor_msgs/LaserScan), stored as MOTL's LaserScan so `motl run`, `motl eval` and the
// leg detector read them as they read a recording's hokuyo.scip. Pure.
//
// File: "MOTLLSC1", u32 version (1), then records: u32 size, `size` bytes (one scan), u32 CRC-32
// of those bytes. A scan: i64 first_step_ns, i64 step_period_ns, f64 first_angle_rad, f64
// angle_increment_rad, f32 min_range_m, f32 max_range_m, u64 sequence, u32 n, n f32 ranges (NaN:
// no measurement), u32 m (0 or n), m f32 intensities. Little-endian.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/laser_scan.hpp"

namespace motl {

inline constexpr char kLaserScanFileMagic[8] = {'M', 'O', 'T', 'L', 'L', 'S', 'C', '1'};
inline constexpr std::uint32_t kLaserScanFileVersion = 1;
inline constexpr std::uint32_t kMaxLaserScanRecordBytes = 1u << 22;  // 4 MiB: ~500,000 ranges

class LaserScanFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The 12 header bytes of a file.
std::vector<std::uint8_t> encode_laser_scan_file_header();
// Throws LaserScanFormatError for another magic or version.
void check_laser_scan_file_header(const std::uint8_t* data, std::size_t size);

// One record (size, scan, CRC) appended to `out`.
void append_laser_scan_record(const LaserScan& scan, std::vector<std::uint8_t>& out);
// The scan of one record's bytes (without the size and CRC fields; the CRC is the caller's to
// check with laser_scan_record_crc). Throws LaserScanFormatError saying what is wrong.
LaserScan decode_laser_scan(const std::uint8_t* data, std::size_t size);
std::uint32_t laser_scan_record_crc(const std::uint8_t* data, std::size_t size);

}  // namespace motl
