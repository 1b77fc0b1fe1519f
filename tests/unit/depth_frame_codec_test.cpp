// depth_frames.bin records: round trip (holes coded as runs, runs longer than a u16 split), and
// every malformed record refused with a reason.

#include "motl/core/depth_frame_codec.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace motl {
namespace {

DepthImage sample_frame(int width = 640, int height = 480) {
  DepthImage f;
  f.stamp_ns = 1'700'000'000'123'456'789LL;
  f.sequence = 7;
  f.width = width;
  f.height = height;
  f.intrinsics = CameraIntrinsics{570.3, 570.4, 319.5, 239.5};
  f.depth_mm.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  // A person-like blob and scattered pixels, holes around them.
  for (int v = 100; v < std::min(300, height); ++v)
    for (int u = 200; u < std::min(260, width); ++u) f.depth_mm[static_cast<std::size_t>(v * width + u)] = static_cast<std::uint16_t>(1800 + u - v);
  f.depth_mm.back() = 65535;
  f.depth_mm.front() = 1;
  return f;
}

std::vector<std::uint8_t> body(const DepthImage& f) {
  std::vector<std::uint8_t> record;
  append_depth_frame_record(f, record);
  std::uint32_t size = 0;
  std::memcpy(&size, record.data(), 4);
  EXPECT_EQ(record.size(), size + 8u);
  std::uint32_t crc = 0;
  std::memcpy(&crc, record.data() + 4 + size, 4);
  EXPECT_EQ(crc, depth_frame_record_crc(record.data() + 4, size));
  return {record.begin() + 4, record.begin() + 4 + size};
}

TEST(DepthFrameCodecTest, RoundTripsEveryFieldAndPixel) {
  const DepthImage f = sample_frame();
  const std::vector<std::uint8_t> b = body(f);
  const DepthImage d = decode_depth_frame(b.data(), b.size());
  EXPECT_EQ(d.stamp_ns, f.stamp_ns);
  EXPECT_EQ(d.sequence, f.sequence);
  EXPECT_EQ(d.width, f.width);
  EXPECT_EQ(d.height, f.height);
  EXPECT_EQ(d.intrinsics.fx, f.intrinsics.fx);
  EXPECT_EQ(d.intrinsics.fy, f.intrinsics.fy);
  EXPECT_EQ(d.intrinsics.cx, f.intrinsics.cx);
  EXPECT_EQ(d.intrinsics.cy, f.intrinsics.cy);
  EXPECT_EQ(d.depth_mm, f.depth_mm);
  // Holes cost one run each: the frame is a small part of its 600 KB.
  EXPECT_LT(b.size(), 12000u * 2 + 1000);
}

TEST(DepthFrameCodecTest, HoleRunsLongerThanASixteenBitCountAreSplit) {
  DepthImage f = sample_frame(1000, 200);
  std::fill(f.depth_mm.begin(), f.depth_mm.end(), std::uint16_t{0});  // 200,000 holes: 4 runs
  const std::vector<std::uint8_t> b = body(f);
  EXPECT_EQ(b.size(), 60u + 4 * 4);  // the fields and the count, then 4 runs of (0, n)
  EXPECT_EQ(decode_depth_frame(b.data(), b.size()).depth_mm, f.depth_mm);
}

TEST(DepthFrameCodecTest, RefusesFramesItCannotWrite) {
  DepthImage f = sample_frame(4, 3);
  f.depth_mm.pop_back();
  std::vector<std::uint8_t> out;
  EXPECT_THROW(append_depth_frame_record(f, out), std::invalid_argument);
  f = sample_frame(4, 3);
  f.width = 0;
  EXPECT_THROW(append_depth_frame_record(f, out), std::invalid_argument);
}

TEST(DepthFrameCodecTest, RefusesMalformedRecordsSayingWhy) {
  const std::vector<std::uint8_t> good = body(sample_frame(4, 3));
  const auto refused = [](std::vector<std::uint8_t> b, const char* why) {
    try {
      decode_depth_frame(b.data(), b.size());
      ADD_FAILURE() << "accepted: " << why;
    } catch (const DepthFrameFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  // Offsets: stamp 0, sequence 8, width 16, height 20, fx 24, fy 32, cx 40, cy 48, count 56.
  refused({good.begin(), good.begin() + 30}, "truncated");
  std::vector<std::uint8_t> b = good;
  b[16] = 0;
  refused(b, "a frame of 0x3 pixels");
  b = good;
  const std::uint32_t huge = 5000;
  std::memcpy(b.data() + 20, &huge, 4);
  refused(b, "a frame of 4x5000 pixels");
  b = good;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(b.data() + 40, &nan, 8);
  refused(b, "intrinsics");
  b = good;
  const double negative = -1.0;
  std::memcpy(b.data() + 24, &negative, 8);
  refused(b, "intrinsics");
  b = good;
  b.push_back(0);
  refused(b, "codes in");
  // 4x3 = 12 pixels: a run of 13 holes, a run of 0, one pixel short, a dangling run marker.
  const auto frame_of = [&](const std::vector<std::uint16_t>& codes) {
    std::vector<std::uint8_t> r(good.begin(), good.begin() + 56);
    const auto put = [&r](std::uint32_t v, int bytes) {
      for (int i = 0; i < bytes; ++i) r.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    };
    put(static_cast<std::uint32_t>(codes.size()), 4);
    for (const std::uint16_t c : codes) put(c, 2);
    return r;
  };
  refused(frame_of({0, 13}), "more pixels than 12");
  refused(frame_of({0, 0, 0, 12}), "a run of 0 holes");
  refused(frame_of({0, 11}), "11 pixels for a 4x3 frame");
  refused(frame_of({5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 0}), "without its length");
  refused(frame_of({5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5}), "more pixels than 12");
  EXPECT_EQ(decode_depth_frame(frame_of({0, 6, 0, 6}).data(), frame_of({0, 6, 0, 6}).size()).depth_mm,
            std::vector<std::uint16_t>(12, 0));
}

TEST(DepthFrameCodecTest, FileHeaderIsCheckedForMagicAndVersion) {
  std::vector<std::uint8_t> h = encode_depth_frame_file_header();
  ASSERT_EQ(h.size(), 12u);
  EXPECT_NO_THROW(check_depth_frame_file_header(h.data(), h.size()));
  EXPECT_THROW(check_depth_frame_file_header(h.data(), 11), DepthFrameFormatError);
  h[8] = 2;
  EXPECT_THROW(check_depth_frame_file_header(h.data(), h.size()), DepthFrameFormatError);
  h = encode_depth_frame_file_header();
  h[0] = 'X';
  EXPECT_THROW(check_depth_frame_file_header(h.data(), h.size()), DepthFrameFormatError);
}

}  // namespace
}  // namespace motl
