#pragma once
// revolutions.bin (tools/sim/FORMATS.md): VLP-16 revolutions that came as points, not packets (a
// ROS bag that holds only sensor_msgs/PointCloud2), stored as MOTL's Revolution so `motl run` and
// `motl eval` read them as they read a recording's vlp16.pcap. Pure.
//
// File: "MOTLREV1", u32 version (1), then records: u32 size, `size` bytes (one revolution), u32
// CRC-32 of those bytes. A revolution: u64 index, i64 start_ns, i64 end_ns, u32 packets, u32
// lost_packets, f64 completeness, u32 n, then n points of f32 x_m, y_m, z_m, u8 intensity, u8
// ring, u8 return kind, u32 stamp offset from start_ns (ns). Little-endian. Distance, azimuth and
// laser id are not stored: complete_point() derives them on reading, as on importing.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/lidar_point.hpp"

namespace motl {

inline constexpr char kRevolutionFileMagic[8] = {'M', 'O', 'T', 'L', 'R', 'E', 'V', '1'};
inline constexpr std::uint32_t kRevolutionFileVersion = 1;
inline constexpr std::uint32_t kMaxRevolutionRecordBytes = 1u << 26;  // 64 MiB: 3.5 million points

class RevolutionFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A point given as Cartesian coordinates (a point cloud's x, y, z, intensity, ring): its distance,
// its azimuth as the VLP-16 measures it (clockwise from x seen from above, [0, 360)) and the laser
// id of its ring (rings 0..7 are the even ids, 8..15 the odd ones).
void complete_point(LidarPoint& p);

std::vector<std::uint8_t> encode_revolution_file_header();
void check_revolution_file_header(const std::uint8_t* data, std::size_t size);  // RevolutionFormatError

// One record appended to `out`. Throws std::invalid_argument for a point stamped before start_ns
// or more than 4.29 s after it.
void append_revolution_record(const Revolution& r, std::vector<std::uint8_t>& out);
// Throws RevolutionFormatError saying what is wrong: a coordinate that is not finite, a ring over
// 15, a return kind MOTL does not know, end before start, completeness outside 0..1, bytes left.
Revolution decode_revolution(const std::uint8_t* data, std::size_t size);
std::uint32_t revolution_record_crc(const std::uint8_t* data, std::size_t size);

}  // namespace motl
