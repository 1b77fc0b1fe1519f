// OpenNI2 depth frames as the Xtion client and the .oni reader receive them, through check_frame
// and copy_depth: the pixel format, size and stride OpenNI reports, and a data buffer of exactly
// the data size it reports. A frame is refused for one of the named reasons, or copied so that
// every pixel of the copy is the frame's, row by row, with the stride's padding left out.
//
// Input: the opened mode (1 byte: 640x480, 320x240, or a small width x height from the next two
// bytes), the frame's pixel format, width, height and stride (little-endian int32 each, as
// given), then its data.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "motl/drivers/xtion_client.hpp"

namespace {

std::int32_t le32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                                   static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kHeader = 3 + 4 * 4;
  if (size < kHeader) return 0;
  int width = 640, height = 480;
  if (data[0] % 4 == 1) {
    width = 320;
    height = 240;
  } else if (data[0] % 4 >= 2) {
    width = 1 + data[1] % 64;
    height = 1 + data[2] % 64;
  }
  // The buffer OpenNI hands over: exactly dataSize bytes on the heap, so that ASan sees a read
  // past it; none at all when the frame has no data.
  const std::vector<std::uint8_t> buffer(data + kHeader, data + size);
  motl::xtion::FrameView frame;
  frame.pixel_format = le32(data + 3);
  frame.width = le32(data + 7);
  frame.height = le32(data + 11);
  frame.stride_bytes = le32(data + 15);
  frame.data_bytes = static_cast<int>(buffer.size());
  frame.data = buffer.empty() ? nullptr : buffer.data();

  motl::xtion::Refusal why{};
  if (!motl::xtion::check_frame(frame, width, height, why)) {
    if (static_cast<std::size_t>(why) >= motl::xtion::kRefusalCount) std::abort();
    return 0;
  }
  motl::DepthImage image;
  image.width = width;
  image.height = height;
  image.depth_mm.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0xBEEF);
  motl::xtion::copy_depth(frame, image);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      std::uint16_t expected;
      std::memcpy(&expected,
                  buffer.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(frame.stride_bytes) +
                      static_cast<std::size_t>(u) * motl::xtion::kBytesPerPixel,
                  sizeof expected);
      if (image.at(u, v) != expected) std::abort();
    }
  }
  return 0;
}
