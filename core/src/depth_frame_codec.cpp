#include "motl/core/depth_frame_codec.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "binary_codec.hpp"

namespace motl {

using detail::ByteReader;
using detail::ByteWriter;
using detail::crc32;
using detail::FormatError;

std::vector<std::uint8_t> encode_depth_frame_file_header() {
  return detail::record_file_header(kDepthFrameFileMagic, kDepthFrameFileVersion);
}

void check_depth_frame_file_header(const std::uint8_t* data, std::size_t size) {
  try {
    detail::check_record_file_header(data, size, kDepthFrameFileMagic, kDepthFrameFileVersion, "depth frame");
  } catch (const FormatError& e) {
    throw DepthFrameFormatError(e.what());
  }
}

void append_depth_frame_record(const DepthImage& f, std::vector<std::uint8_t>& out) {
  if (f.width < 1 || f.height < 1 || f.width > kMaxDepthFrameSide || f.height > kMaxDepthFrameSide ||
      f.depth_mm.size() != static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height))
    throw std::invalid_argument("a depth frame of " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                                " with " + std::to_string(f.depth_mm.size()) + " values");
  std::vector<std::uint16_t> codes;
  codes.reserve(f.depth_mm.size() / 4);
  for (std::size_t i = 0; i < f.depth_mm.size();) {
    if (f.depth_mm[i] != 0) {
      codes.push_back(f.depth_mm[i++]);
      continue;
    }
    std::size_t n = 0;
    while (i < f.depth_mm.size() && f.depth_mm[i] == 0 && n < 0xFFFF) ++i, ++n;
    codes.push_back(0);
    codes.push_back(static_cast<std::uint16_t>(n));
  }
  ByteWriter w;
  w.i64(f.stamp_ns);
  w.u64(f.sequence);
  w.u32(static_cast<std::uint32_t>(f.width));
  w.u32(static_cast<std::uint32_t>(f.height));
  w.f64(f.intrinsics.fx);
  w.f64(f.intrinsics.fy);
  w.f64(f.intrinsics.cx);
  w.f64(f.intrinsics.cy);
  w.u32(static_cast<std::uint32_t>(codes.size()));
  w.raw(codes.data(), codes.size() * sizeof(std::uint16_t));
  detail::append_record(w.bytes(), out);
}

std::uint32_t depth_frame_record_crc(const std::uint8_t* data, std::size_t size) { return crc32(data, size); }

DepthImage decode_depth_frame(const std::uint8_t* data, std::size_t size) {
  try {
    ByteReader r(data, size);
    DepthImage f;
    f.stamp_ns = r.i64();
    f.sequence = r.u64();
    const std::uint32_t width = r.u32();
    const std::uint32_t height = r.u32();
    if (width < 1 || height < 1 || width > kMaxDepthFrameSide || height > kMaxDepthFrameSide)
      throw DepthFrameFormatError("a frame of " + std::to_string(width) + "x" + std::to_string(height) +
                                  " pixels (1.." + std::to_string(kMaxDepthFrameSide) + " a side)");
    f.width = static_cast<int>(width);
    f.height = static_cast<int>(height);
    f.intrinsics.fx = r.f64();
    f.intrinsics.fy = r.f64();
    f.intrinsics.cx = r.f64();
    f.intrinsics.cy = r.f64();
    const CameraIntrinsics& k = f.intrinsics;
    if (!(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) || !std::isfinite(k.cx) ||
        !std::isfinite(k.cy))
      throw DepthFrameFormatError("intrinsics fx " + std::to_string(k.fx) + ", fy " + std::to_string(k.fy) + ", cx " +
                                  std::to_string(k.cx) + ", cy " + std::to_string(k.cy) + " are not usable");
    const std::uint32_t count = r.u32();
    if (static_cast<std::uint64_t>(count) * 2 != r.remaining())
      throw DepthFrameFormatError(std::to_string(count) + " codes in " + std::to_string(r.remaining()) + " bytes");
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    f.depth_mm.assign(pixels, 0);
    std::size_t at = 0;
    for (std::uint32_t i = 0; i < count; ++i) {
      std::uint16_t code = 0;
      r.raw(&code, sizeof code);
      if (code != 0) {
        if (at == pixels) throw DepthFrameFormatError("more pixels than " + std::to_string(pixels));
        f.depth_mm[at++] = code;
        continue;
      }
      if (++i == count) throw DepthFrameFormatError("a run of holes without its length");
      std::uint16_t n = 0;
      r.raw(&n, sizeof n);
      if (n == 0) throw DepthFrameFormatError("a run of 0 holes");
      if (pixels - at < n) throw DepthFrameFormatError("more pixels than " + std::to_string(pixels));
      at += n;  // already 0
    }
    if (at != pixels)
      throw DepthFrameFormatError(std::to_string(at) + " pixels for a " + std::to_string(width) + "x" +
                                  std::to_string(height) + " frame");
    return f;
  } catch (const FormatError& e) {
    throw DepthFrameFormatError(e.what());
  }
}

}  // namespace motl
