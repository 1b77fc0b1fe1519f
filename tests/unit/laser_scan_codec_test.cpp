// laser_scans.bin records: round trip, and every malformed record refused with a reason.

#include "motl/core/laser_scan_codec.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace motl {
namespace {

LaserScan sample_scan() {
  LaserScan s;
  s.first_step_ns = 1'700'000'000'123'456'789LL;
  s.step_period_ns = 17'361;
  s.first_angle_rad = -2.356194490192345;
  s.angle_increment_rad = 0.004363323129985824;
  s.min_range_m = 0.023f;
  s.max_range_m = 30.0f;
  s.sequence = 42;
  s.range_m = {1.5f, std::numeric_limits<float>::quiet_NaN(), 29.9f, 0.023f};
  s.intensity = {10.0f, 0.0f, 3.0f, 7.5f};
  return s;
}

// The scan bytes of a one-record encoding (without the size and CRC fields).
std::vector<std::uint8_t> body(const LaserScan& s) {
  std::vector<std::uint8_t> record;
  append_laser_scan_record(s, record);
  std::uint32_t size = 0;
  std::memcpy(&size, record.data(), 4);
  EXPECT_EQ(record.size(), size + 8u);
  std::uint32_t crc = 0;
  std::memcpy(&crc, record.data() + 4 + size, 4);
  EXPECT_EQ(crc, laser_scan_record_crc(record.data() + 4, size));
  return {record.begin() + 4, record.begin() + 4 + size};
}

TEST(LaserScanCodecTest, RoundTripsEveryField) {
  const LaserScan s = sample_scan();
  const std::vector<std::uint8_t> b = body(s);
  const LaserScan d = decode_laser_scan(b.data(), b.size());
  EXPECT_EQ(d.first_step_ns, s.first_step_ns);
  EXPECT_EQ(d.step_period_ns, s.step_period_ns);
  EXPECT_EQ(d.first_angle_rad, s.first_angle_rad);
  EXPECT_EQ(d.angle_increment_rad, s.angle_increment_rad);
  EXPECT_EQ(d.min_range_m, s.min_range_m);
  EXPECT_EQ(d.max_range_m, s.max_range_m);
  EXPECT_EQ(d.sequence, s.sequence);
  ASSERT_EQ(d.range_m.size(), 4u);
  EXPECT_EQ(d.range_m[0], 1.5f);
  EXPECT_TRUE(std::isnan(d.range_m[1]));
  EXPECT_EQ(d.intensity, s.intensity);
  LaserScan no_intensity = s;
  no_intensity.intensity.clear();
  const std::vector<std::uint8_t> b2 = body(no_intensity);
  EXPECT_TRUE(decode_laser_scan(b2.data(), b2.size()).intensity.empty());
}

TEST(LaserScanCodecTest, EveryTruncationAndTrailingByteIsRefused) {
  const std::vector<std::uint8_t> b = body(sample_scan());
  for (std::size_t n = 0; n < b.size(); ++n) EXPECT_THROW(decode_laser_scan(b.data(), n), LaserScanFormatError) << n;
  std::vector<std::uint8_t> longer = b;
  longer.push_back(0);
  EXPECT_THROW(decode_laser_scan(longer.data(), longer.size()), LaserScanFormatError);
}

TEST(LaserScanCodecTest, ImpossibleScansAreRefused) {
  const auto refused = [](LaserScan s) {
    const std::vector<std::uint8_t> b = body(s);
    EXPECT_THROW(decode_laser_scan(b.data(), b.size()), LaserScanFormatError);
  };
  LaserScan s = sample_scan();
  s.range_m[0] = 31.0f;  // beyond max_range_m
  refused(s);
  s = sample_scan();
  s.range_m[0] = std::numeric_limits<float>::infinity();
  refused(s);
  s = sample_scan();
  s.intensity.pop_back();  // neither none nor one per range
  refused(s);
  s = sample_scan();
  s.angle_increment_rad = 0.0;
  refused(s);
  s = sample_scan();
  s.max_range_m = s.min_range_m;
  refused(s);
  s = sample_scan();
  s.step_period_ns = -1;
  refused(s);
  // A count that claims more ranges than there are bytes.
  std::vector<std::uint8_t> b = body(sample_scan());
  const std::uint32_t huge = 0x40000000;
  std::memcpy(b.data() + 48, &huge, 4);  // the range count follows 48 bytes of fixed fields
  EXPECT_THROW(decode_laser_scan(b.data(), b.size()), LaserScanFormatError);
}

TEST(LaserScanCodecTest, TheFileHeaderIsChecked) {
  std::vector<std::uint8_t> h = encode_laser_scan_file_header();
  ASSERT_EQ(h.size(), 12u);
  EXPECT_NO_THROW(check_laser_scan_file_header(h.data(), h.size()));
  EXPECT_THROW(check_laser_scan_file_header(h.data(), 11), LaserScanFormatError);
  h[8] = 2;  // version 2
  EXPECT_THROW(check_laser_scan_file_header(h.data(), h.size()), LaserScanFormatError);
  h = encode_laser_scan_file_header();
  h[0] = 'X';
  EXPECT_THROW(check_laser_scan_file_header(h.data(), h.size()), LaserScanFormatError);
}

}  // namespace
}  // namespace motl
