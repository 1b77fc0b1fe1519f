// revolutions.bin records: round trip (distance, azimuth and laser id derived from x, y, z and the
// ring), and every malformed record refused with a reason.

#include "motl/core/revolution_codec.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace motl {
namespace {

Revolution sample() {
  Revolution r;
  r.index = 12;
  r.start_ns = 1'700'000'000'000'000'000LL;
  r.end_ns = r.start_ns + 99'000'000;
  r.packets = 75;
  r.lost_packets = 1;
  r.completeness = 0.97;
  for (int i = 0; i < 16; ++i) {
    LidarPoint p;
    const float f = static_cast<float>(i);
    p.x_m = std::cos(f * 0.4f) * (2.0f + f);
    p.y_m = std::sin(f * 0.4f) * (2.0f + f);
    p.z_m = -0.5f + 0.1f * static_cast<float>(i);
    p.intensity = static_cast<std::uint8_t>(10 * i);
    p.ring = static_cast<std::uint8_t>(i);
    p.return_kind = i % 3 == 0 ? ReturnKind::kLast : ReturnKind::kStrongest;
    p.stamp_ns = r.start_ns + i * 6'000'000LL;
    complete_point(p);
    r.points.push_back(p);
  }
  return r;
}

std::vector<std::uint8_t> body(const Revolution& r) {
  std::vector<std::uint8_t> record;
  append_revolution_record(r, record);
  std::uint32_t size = 0, crc = 0;
  std::memcpy(&size, record.data(), 4);
  EXPECT_EQ(record.size(), size + 8u);
  std::memcpy(&crc, record.data() + 4 + size, 4);
  EXPECT_EQ(crc, revolution_record_crc(record.data() + 4, size));
  return {record.begin() + 4, record.begin() + 4 + size};
}

TEST(RevolutionCodecTest, CompletePointFollowsTheVlp16Conventions) {
  LidarPoint p;
  p.x_m = 0.0f;
  p.y_m = -2.0f;  // to the right: 90 degrees clockwise from x
  p.z_m = 0.0f;
  p.ring = 9;
  complete_point(p);
  EXPECT_FLOAT_EQ(p.distance_m, 2.0f);
  EXPECT_NEAR(p.azimuth_deg, 90.0f, 1e-4);
  EXPECT_EQ(p.laser, 3);  // ring 9: the second of the odd, upward ids
  p.y_m = 2.0f;
  p.ring = 2;
  complete_point(p);
  EXPECT_NEAR(p.azimuth_deg, 270.0f, 1e-4);
  EXPECT_EQ(p.laser, 4);
  // Just clockwise of x: under 360 degrees in double, 360 in float, so 0 (found by fuzzing).
  p.x_m = 1e6f;
  p.y_m = 1e-3f;
  complete_point(p);
  EXPECT_GE(p.azimuth_deg, 0.0f);
  EXPECT_LT(p.azimuth_deg, 360.0f);
}

TEST(RevolutionCodecTest, RoundTripsEveryStoredField) {
  const Revolution r = sample();
  const std::vector<std::uint8_t> b = body(r);
  const Revolution d = decode_revolution(b.data(), b.size());
  EXPECT_EQ(d.index, r.index);
  EXPECT_EQ(d.start_ns, r.start_ns);
  EXPECT_EQ(d.end_ns, r.end_ns);
  EXPECT_EQ(d.packets, r.packets);
  EXPECT_EQ(d.lost_packets, r.lost_packets);
  EXPECT_EQ(d.completeness, r.completeness);
  ASSERT_EQ(d.points.size(), r.points.size());
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const LidarPoint &a = d.points[i], &e = r.points[i];
    EXPECT_EQ(a.x_m, e.x_m);
    EXPECT_EQ(a.y_m, e.y_m);
    EXPECT_EQ(a.z_m, e.z_m);
    EXPECT_EQ(a.intensity, e.intensity);
    EXPECT_EQ(a.ring, e.ring);
    EXPECT_EQ(a.laser, e.laser);
    EXPECT_EQ(a.return_kind, e.return_kind);
    EXPECT_EQ(a.stamp_ns, e.stamp_ns);
    EXPECT_EQ(a.distance_m, e.distance_m);
    EXPECT_EQ(a.azimuth_deg, e.azimuth_deg);
  }
  EXPECT_EQ(b.size(), 44u + 16u * 19u);
}

TEST(RevolutionCodecTest, RefusesWhatItCannotStoreOrRead) {
  Revolution r = sample();
  r.points[3].stamp_ns = r.start_ns - 1;
  std::vector<std::uint8_t> out;
  EXPECT_THROW(append_revolution_record(r, out), std::invalid_argument);

  const std::vector<std::uint8_t> good = body(sample());
  const auto refused = [](std::vector<std::uint8_t> b, const char* why) {
    try {
      decode_revolution(b.data(), b.size());
      ADD_FAILURE() << "accepted: " << why;
    } catch (const RevolutionFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  // Offsets: index 0, start 8, end 16, packets 24, lost 28, completeness 32, n 40, points 44.
  refused({good.begin(), good.begin() + 20}, "truncated");
  std::vector<std::uint8_t> b = good;
  const std::int64_t early = sample().start_ns - 1;  // end one ns before start
  std::memcpy(b.data() + 16, &early, 8);
  refused(b, "ends before it starts");
  b = good;
  const double two = 2.0;
  std::memcpy(b.data() + 32, &two, 8);
  refused(b, "completeness 2");
  b = good;
  b.push_back(0);
  refused(b, "points in");
  b = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(b.data() + 44, &nan, 4);
  refused(b, "not finite");
  b = good;
  b[44 + 13] = 16;  // the first point's ring
  refused(b, "ring 16");
  b = good;
  b[44 + 14] = 7;  // its return kind
  refused(b, "return kind 7");
  std::vector<std::uint8_t> h = encode_revolution_file_header();
  EXPECT_NO_THROW(check_revolution_file_header(h.data(), h.size()));
  h[8] = 9;
  EXPECT_THROW(check_revolution_file_header(h.data(), h.size()), RevolutionFormatError);
}

}  // namespace
}  // namespace motl
