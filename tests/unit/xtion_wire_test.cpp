// The simulated Xtion's socket protocol (xtion_wire.hpp): what the server encodes, the plugin
// decodes, field by field, and the headers it must not try to frame past.

#include "motl/sim/xtion_wire.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>

namespace motl::sim::xtion_wire {
namespace {

TEST(XtionWireTest, HelloRoundTripsEveryField) {
  Hello in;
  in.width_px = 320;
  in.height_px = 240;
  in.fps = 60;
  in.hfov_rad = 1.0f;
  in.vfov_rad = 0.75f;
  in.serial = "SIM0042";
  std::array<std::uint8_t, kHelloBytes> bytes{};
  encode_hello(in, bytes.data());
  Hello out;
  ASSERT_EQ(decode_hello(bytes.data(), out), DecodeError::kNone);
  EXPECT_EQ(out.width_px, 320u);
  EXPECT_EQ(out.height_px, 240u);
  EXPECT_EQ(out.fps, 60u);
  EXPECT_FLOAT_EQ(out.hfov_rad, 1.0f);
  EXPECT_FLOAT_EQ(out.vfov_rad, 0.75f);
  EXPECT_EQ(out.serial, "SIM0042");
}

TEST(XtionWireTest, HelloSerialIsCutToItsField) {
  Hello in;
  in.serial = std::string(2 * kSerialBytes, 'x');
  std::array<std::uint8_t, kHelloBytes> bytes{};
  encode_hello(in, bytes.data());
  Hello out;
  ASSERT_EQ(decode_hello(bytes.data(), out), DecodeError::kNone);
  EXPECT_EQ(out.serial.size(), kSerialBytes);
}

TEST(XtionWireTest, HelloWithBadMagicVersionOrModeIsRejected) {
  std::array<std::uint8_t, kHelloBytes> bytes{};
  encode_hello(Hello{}, bytes.data());
  Hello out;
  auto bad = bytes;
  bad[hello::kMagic] ^= 0xff;
  EXPECT_EQ(decode_hello(bad.data(), out), DecodeError::kBadMagic);
  bad = bytes;
  bad[hello::kVersion] = 9;
  EXPECT_EQ(decode_hello(bad.data(), out), DecodeError::kBadVersion);
  bad = bytes;
  std::memset(bad.data() + hello::kWidth, 0, 4);
  EXPECT_EQ(decode_hello(bad.data(), out), DecodeError::kOutOfBounds);
  bad = bytes;
  const std::uint32_t long_serial = kSerialBytes + 1;
  std::memcpy(bad.data() + hello::kSerialLength, &long_serial, 4);
  EXPECT_EQ(decode_hello(bad.data(), out), DecodeError::kOutOfBounds);
}

TEST(XtionWireTest, FrameHeaderRoundTripsEveryField) {
  FrameHeader in = depth_frame_header(7, 123456789012ull, 640, 480);
  EXPECT_EQ(in.stride_bytes, 1280u);
  EXPECT_EQ(in.payload_bytes, 1280u * 480u);
  std::array<std::uint8_t, kFrameHeaderBytes> bytes{};
  encode_frame_header(in, bytes.data());
  FrameHeader out;
  ASSERT_EQ(decode_frame_header(bytes.data(), out), DecodeError::kNone);
  EXPECT_EQ(out.index, 7u);
  EXPECT_EQ(out.timestamp_us, 123456789012ull);
  EXPECT_EQ(out.width_px, 640u);
  EXPECT_EQ(out.height_px, 480u);
  EXPECT_EQ(out.pixel_format, kPixelFormatDepth1Mm);
  EXPECT_EQ(out.stride_bytes, 1280u);
  EXPECT_EQ(out.payload_bytes, 1280u * 480u);
}

TEST(XtionWireTest, InconsistentButBoundedFramesPassForTheClientToRefuse) {
  FrameHeader in = depth_frame_header(1, 1, 640, 480);
  in.stride_bytes = 0;
  in.pixel_format = kPixelFormatGray16;
  in.payload_bytes = 100;
  std::array<std::uint8_t, kFrameHeaderBytes> bytes{};
  encode_frame_header(in, bytes.data());
  FrameHeader out;
  ASSERT_EQ(decode_frame_header(bytes.data(), out), DecodeError::kNone);
  EXPECT_EQ(out.stride_bytes, 0u);
  EXPECT_EQ(out.pixel_format, kPixelFormatGray16);
  EXPECT_EQ(out.payload_bytes, 100u);
}

TEST(XtionWireTest, UnframeableHeadersAreRejectedAndLeaveTheOutputAlone) {
  const FrameHeader good = depth_frame_header(1, 2, 640, 480);
  std::array<std::uint8_t, kFrameHeaderBytes> bytes{};
  FrameHeader out = depth_frame_header(99, 99, 1, 1);
  const FrameHeader before = out;

  encode_frame_header(good, bytes.data());
  bytes[frame::kMagic] ^= 0x01;
  EXPECT_EQ(decode_frame_header(bytes.data(), out), DecodeError::kBadMagic);

  FrameHeader big = good;
  big.payload_bytes = kMaxPayloadBytes + 1;
  encode_frame_header(big, bytes.data());
  EXPECT_EQ(decode_frame_header(bytes.data(), out), DecodeError::kOutOfBounds);

  FrameHeader wide = good;
  wide.width_px = kMaxWidthPx + 1;
  encode_frame_header(wide, bytes.data());
  EXPECT_EQ(decode_frame_header(bytes.data(), out), DecodeError::kOutOfBounds);

  FrameHeader format = good;
  format.pixel_format = kMaxPixelFormatCode + 1;
  encode_frame_header(format, bytes.data());
  EXPECT_EQ(decode_frame_header(bytes.data(), out), DecodeError::kOutOfBounds);

  EXPECT_EQ(out.index, before.index);
  EXPECT_EQ(out.width_px, before.width_px);
}

}  // namespace
}  // namespace motl::sim::xtion_wire
