#pragma once
// The simulated Xtion's socket protocol: what motl::sim::XtionServer sends to the OpenNI2 driver
// plugin (tools/sim/openni/) that makes libOpenNI2 see it as a depth camera. Header-only and free
// of MOTL libraries and of OpenNI: the plugin includes it alone.
//
// Transport: a Unix-domain stream socket; the server writes, the plugin only reads. Both ends are
// on one host, so integers and floats are in host byte order, copied with memcpy (never a struct
// cast onto the buffer).
//
//   Hello, once per connection, first (kHelloBytes):
//     off size
//       0    4  magic kHelloMagic
//       4    2  version kVersion
//       6    2  reserved, 0
//       8    4  width, px              the mode the camera starts in
//      12    4  height, px
//      16    4  frames per second
//      20    4  horizontal field of view, rad (float32)
//      24    4  vertical field of view, rad (float32)
//      28    4  serial length, bytes (<= kSerialBytes)
//      32   32  serial, NUL padded
//
//   then frames, each a header (kFrameHeaderBytes) and its payload:
//       0    4  magic kFrameMagic
//       4    4  frame index (the camera's counter, wraps)
//       8    8  device timestamp, µs (the camera's clock)
//      16    4  width, px
//      20    4  height, px
//      24    4  pixel format, an OniPixelFormat code (kPixelFormatDepth1Mm = 100, 1 mm a unit)
//      28    4  stride, bytes a row
//      32    4  payload, bytes (the pixels, row after row)
//      36    4  reserved, 0
//
// The decoder only checks what it needs to frame the stream safely: the magic, and every size
// within the bounds below. Values inside them pass as they are, consistent or not (a payload
// shorter than stride·height, a pixel format that is not depth, a zero stride): the simulator
// sends such frames on purpose, and the OpenNI client is the one that must refuse them. A header
// that fails the check cannot be framed past, so the reader drops the connection.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace motl::sim::xtion_wire {

inline constexpr std::uint32_t kHelloMagic = 0x3148584Du;  // "MXH1" in memory order (little-endian hosts)
inline constexpr std::uint32_t kFrameMagic = 0x3146584Du;  // "MXF1"
inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::size_t kHelloBytes = 64;
inline constexpr std::size_t kFrameHeaderBytes = 40;
inline constexpr std::size_t kSerialBytes = 32;

inline constexpr std::uint32_t kPixelFormatDepth1Mm = 100;  // ONI_PIXEL_FORMAT_DEPTH_1_MM
inline constexpr std::uint32_t kPixelFormatGray16 = 203;    // ONI_PIXEL_FORMAT_GRAY16
inline constexpr std::uint32_t kBytesPerDepthPixel = 2;     // uint16 millimetres, 0 = no data

// Bounds of a frame the reader accepts. The payload bound is what the plugin allocates per
// OpenNI frame buffer: twice a VGA depth frame, room for a deliberately oversized one.
inline constexpr std::uint32_t kMaxWidthPx = 2048;
inline constexpr std::uint32_t kMaxHeightPx = 2048;
inline constexpr std::uint32_t kMaxStrideBytes = 16 * kMaxWidthPx;
inline constexpr std::uint32_t kMaxPayloadBytes = 2 * 640 * 480 * kBytesPerDepthPixel;
inline constexpr std::uint32_t kMaxPixelFormatCode = 255;  // OniPixelFormat's codes are below
inline constexpr std::uint32_t kMaxFps = 1000;

// Offsets of the hello's fields.
namespace hello {
inline constexpr std::size_t kMagic = 0;
inline constexpr std::size_t kVersion = 4;
inline constexpr std::size_t kWidth = 8;
inline constexpr std::size_t kHeight = 12;
inline constexpr std::size_t kFps = 16;
inline constexpr std::size_t kHfov = 20;
inline constexpr std::size_t kVfov = 24;
inline constexpr std::size_t kSerialLength = 28;
inline constexpr std::size_t kSerial = 32;
static_assert(kSerial + kSerialBytes == kHelloBytes);
}  // namespace hello

// Offsets of a frame header's fields.
namespace frame {
inline constexpr std::size_t kMagic = 0;
inline constexpr std::size_t kIndex = 4;
inline constexpr std::size_t kTimestampUs = 8;
inline constexpr std::size_t kWidth = 16;
inline constexpr std::size_t kHeight = 20;
inline constexpr std::size_t kPixelFormat = 24;
inline constexpr std::size_t kStride = 28;
inline constexpr std::size_t kPayload = 32;
inline constexpr std::size_t kReserved = 36;
static_assert(kReserved + 4 == kFrameHeaderBytes);
}  // namespace frame

struct Hello {
  std::uint32_t width_px = 640;
  std::uint32_t height_px = 480;
  std::uint32_t fps = 30;
  float hfov_rad = 1.017074704f;  // a PrimeSense PS1080 unit's report (58.27°)
  float vfov_rad = 0.791989565f;  // (45.38°)
  std::string serial;             // at most kSerialBytes bytes are sent
};

struct FrameHeader {
  std::uint32_t index = 0;
  std::uint64_t timestamp_us = 0;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::uint32_t pixel_format = kPixelFormatDepth1Mm;
  std::uint32_t stride_bytes = 0;
  std::uint32_t payload_bytes = 0;
};

enum class DecodeError : std::uint8_t {
  kNone,
  kBadMagic,
  kBadVersion,
  kOutOfBounds,  // a size, the pixel format code or the frame rate beyond the bounds above
};

inline const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "none";
    case DecodeError::kBadMagic: return "bad magic";
    case DecodeError::kBadVersion: return "unsupported version";
    case DecodeError::kOutOfBounds: return "field out of bounds";
  }
  return "unknown";
}

namespace detail {
template <typename T>
inline void put(std::uint8_t* out, std::size_t offset, T value) {
  std::memcpy(out + offset, &value, sizeof value);
}
template <typename T>
inline T get(const std::uint8_t* in, std::size_t offset) {
  T value;
  std::memcpy(&value, in + offset, sizeof value);
  return value;
}
}  // namespace detail

// out: kHelloBytes bytes.
inline void encode_hello(const Hello& h, std::uint8_t* out) {
  std::memset(out, 0, kHelloBytes);
  detail::put(out, hello::kMagic, kHelloMagic);
  detail::put(out, hello::kVersion, kVersion);
  detail::put(out, hello::kWidth, h.width_px);
  detail::put(out, hello::kHeight, h.height_px);
  detail::put(out, hello::kFps, h.fps);
  detail::put(out, hello::kHfov, h.hfov_rad);
  detail::put(out, hello::kVfov, h.vfov_rad);
  const std::size_t n = h.serial.size() < kSerialBytes ? h.serial.size() : kSerialBytes;
  detail::put(out, hello::kSerialLength, static_cast<std::uint32_t>(n));
  std::memcpy(out + hello::kSerial, h.serial.data(), n);
}

// in: kHelloBytes bytes.
inline DecodeError decode_hello(const std::uint8_t* in, Hello& h) {
  if (detail::get<std::uint32_t>(in, hello::kMagic) != kHelloMagic) return DecodeError::kBadMagic;
  if (detail::get<std::uint16_t>(in, hello::kVersion) != kVersion) return DecodeError::kBadVersion;
  const auto width = detail::get<std::uint32_t>(in, hello::kWidth);
  const auto height = detail::get<std::uint32_t>(in, hello::kHeight);
  const auto fps = detail::get<std::uint32_t>(in, hello::kFps);
  const auto serial_length = detail::get<std::uint32_t>(in, hello::kSerialLength);
  if (width == 0 || width > kMaxWidthPx || height == 0 || height > kMaxHeightPx || fps == 0 || fps > kMaxFps ||
      serial_length > kSerialBytes) {
    return DecodeError::kOutOfBounds;
  }
  h.width_px = width;
  h.height_px = height;
  h.fps = fps;
  h.hfov_rad = detail::get<float>(in, hello::kHfov);
  h.vfov_rad = detail::get<float>(in, hello::kVfov);
  h.serial.assign(reinterpret_cast<const char*>(in + hello::kSerial), serial_length);
  return DecodeError::kNone;
}

// out: kFrameHeaderBytes bytes.
inline void encode_frame_header(const FrameHeader& f, std::uint8_t* out) {
  detail::put(out, frame::kMagic, kFrameMagic);
  detail::put(out, frame::kIndex, f.index);
  detail::put(out, frame::kTimestampUs, f.timestamp_us);
  detail::put(out, frame::kWidth, f.width_px);
  detail::put(out, frame::kHeight, f.height_px);
  detail::put(out, frame::kPixelFormat, f.pixel_format);
  detail::put(out, frame::kStride, f.stride_bytes);
  detail::put(out, frame::kPayload, f.payload_bytes);
  detail::put(out, frame::kReserved, std::uint32_t{0});
}

// in: kFrameHeaderBytes bytes. Allocates nothing.
inline DecodeError decode_frame_header(const std::uint8_t* in, FrameHeader& f) {
  if (detail::get<std::uint32_t>(in, frame::kMagic) != kFrameMagic) return DecodeError::kBadMagic;
  FrameHeader h;
  h.index = detail::get<std::uint32_t>(in, frame::kIndex);
  h.timestamp_us = detail::get<std::uint64_t>(in, frame::kTimestampUs);
  h.width_px = detail::get<std::uint32_t>(in, frame::kWidth);
  h.height_px = detail::get<std::uint32_t>(in, frame::kHeight);
  h.pixel_format = detail::get<std::uint32_t>(in, frame::kPixelFormat);
  h.stride_bytes = detail::get<std::uint32_t>(in, frame::kStride);
  h.payload_bytes = detail::get<std::uint32_t>(in, frame::kPayload);
  if (h.width_px > kMaxWidthPx || h.height_px > kMaxHeightPx || h.stride_bytes > kMaxStrideBytes ||
      h.payload_bytes > kMaxPayloadBytes || h.pixel_format > kMaxPixelFormatCode) {
    return DecodeError::kOutOfBounds;
  }
  f = h;
  return DecodeError::kNone;
}

// The header of a well-formed depth frame of width × height pixels, rows packed.
inline FrameHeader depth_frame_header(std::uint32_t index, std::uint64_t timestamp_us, std::uint32_t width_px,
                                      std::uint32_t height_px) {
  FrameHeader f;
  f.index = index;
  f.timestamp_us = timestamp_us;
  f.width_px = width_px;
  f.height_px = height_px;
  f.pixel_format = kPixelFormatDepth1Mm;
  f.stride_bytes = width_px * kBytesPerDepthPixel;
  f.payload_bytes = f.stride_bytes * height_px;
  return f;
}

}  // namespace motl::sim::xtion_wire
