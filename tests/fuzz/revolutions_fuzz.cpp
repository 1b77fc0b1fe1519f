// revolutions.bin records through decode_revolution: a record is refused with
// RevolutionFormatError or accepted; an accepted revolution holds finite points of rings 0..15,
// and encodes to the same bytes.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "motl/core/revolution_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  motl::Revolution r;
  try {
    r = motl::decode_revolution(data, size);
  } catch (const motl::RevolutionFormatError&) {
    return 0;
  }
  for (const motl::LidarPoint& p : r.points) {
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m) || p.ring > 15 || p.laser > 15) std::abort();
    if (!(p.azimuth_deg >= 0.0f && p.azimuth_deg < 360.0f)) std::abort();
  }
  std::vector<std::uint8_t> record;
  motl::append_revolution_record(r, record);
  if (record.size() != size + 8 || std::memcmp(record.data() + 4, data, size) != 0) std::abort();
  return 0;
}
