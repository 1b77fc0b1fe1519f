// laser_scans.bin records through decode_laser_scan: a record is refused with
// LaserScanFormatError or accepted; an accepted scan encodes back to the same bytes and holds only
// ranges within its limits or NaN.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "motl/core/laser_scan_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  motl::LaserScan scan;
  try {
    scan = motl::decode_laser_scan(data, size);
  } catch (const motl::LaserScanFormatError&) {
    return 0;
  }
  for (const float r : scan.range_m)
    if (!std::isnan(r) && !(r >= scan.min_range_m && r <= scan.max_range_m)) std::abort();
  if (!scan.intensity.empty() && scan.intensity.size() != scan.range_m.size()) std::abort();
  std::vector<std::uint8_t> record;
  motl::append_laser_scan_record(scan, record);
  // size, the scan's bytes, CRC: the middle is the input, bit for bit (NaN payloads included).
  if (record.size() != size + 8 || std::memcmp(record.data() + 4, data, size) != 0) std::abort();
  return 0;
}
