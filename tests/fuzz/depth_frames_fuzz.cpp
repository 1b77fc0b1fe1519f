// depth_frames.bin records through decode_depth_frame: a record is refused with
// DepthFrameFormatError or accepted; an accepted frame has width·height pixels and usable
// intrinsics, and encodes to a record that decodes to the same frame.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "motl/core/depth_frame_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  motl::DepthImage frame;
  try {
    frame = motl::decode_depth_frame(data, size);
  } catch (const motl::DepthFrameFormatError&) {
    return 0;
  }
  if (frame.depth_mm.size() != static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height)) std::abort();
  if (!(frame.intrinsics.fx > 0.0) || !(frame.intrinsics.fy > 0.0)) std::abort();
  std::vector<std::uint8_t> record;
  motl::append_depth_frame_record(frame, record);
  // Runs are re-coded at their longest, so the bytes may differ; the frame may not.
  const motl::DepthImage again = motl::decode_depth_frame(record.data() + 4, record.size() - 8);
  if (again.depth_mm != frame.depth_mm || again.stamp_ns != frame.stamp_ns || again.sequence != frame.sequence ||
      again.width != frame.width || again.height != frame.height)
    std::abort();
  return 0;
}
