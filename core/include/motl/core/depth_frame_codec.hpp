#pragma once
// depth_frames.bin (tools/sim/FORMATS.md): depth frames that did not come through OpenNI2 (a ROS
// bag's sensor_msgs/Image with its CameraInfo), stored as MOTL's DepthImage so `motl run` and
// `motl eval` read them as they read a recording's xtion.oni. Pure.
//
// File: "MOTLDEP1", u32 version (1), then records: u32 size, `size` bytes (one frame), u32 CRC-32
// of those bytes. A frame: i64 stamp_ns (host timeline), u64 sequence, u32 width, u32 height, f64
// fx, fy, cx, cy, u32 count, then `count` u16 codes: a code v > 0 is one pixel of v mm, a code 0 is
// followed by u16 n >= 1, n pixels of no data (a depth image is mostly holes and background:
// this keeps a 640x480 frame at a fraction of its 600 KB). Little-endian.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/depth_image.hpp"

namespace motl {

inline constexpr char kDepthFrameFileMagic[8] = {'M', 'O', 'T', 'L', 'D', 'E', 'P', '1'};
inline constexpr std::uint32_t kDepthFrameFileVersion = 1;
inline constexpr std::uint32_t kMaxDepthFrameRecordBytes = 1u << 25;  // 32 MiB: 4096x4096 without one hole
inline constexpr int kMaxDepthFrameSide = 4096;

class DepthFrameFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The 12 header bytes of a file.
std::vector<std::uint8_t> encode_depth_frame_file_header();
// Throws DepthFrameFormatError for another magic or version.
void check_depth_frame_file_header(const std::uint8_t* data, std::size_t size);

// One record (size, frame, CRC) appended to `out`. The frame's sides are 1..kMaxDepthFrameSide and
// depth_mm holds width·height values (std::invalid_argument otherwise).
void append_depth_frame_record(const DepthImage& frame, std::vector<std::uint8_t>& out);
// The frame of one record's bytes (without the size and CRC fields; the CRC is the caller's to
// check with depth_frame_record_crc). Throws DepthFrameFormatError saying what is wrong: sides out
// of range, intrinsics not finite or focal lengths not positive, runs that do not cover the image
// exactly, bytes left over.
DepthImage decode_depth_frame(const std::uint8_t* data, std::size_t size);
std::uint32_t depth_frame_record_crc(const std::uint8_t* data, std::size_t size);

}  // namespace motl
