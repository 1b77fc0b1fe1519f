// VLP-16 codec: real captures, encode/decode, timing, dual return, position packets.

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_packet.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "vlp16_synth.hpp"

namespace motl::vlp16 {
namespace {

const std::string kData = MOTL_TEST_DATA_DIR;

struct Decoded {
  std::vector<Revolution> revolutions;
  StreamCounters counters;
  std::string last_error;
};

Decoded decode_file(const std::string& path) {
  PcapSource source({path, {}});
  Stream stream;
  Decoded out;
  Datagram d;
  while (source.read(d, std::chrono::milliseconds(0)) == ReadResult::kDatagram) stream.add(d, out.revolutions);
  if (auto last = stream.finish()) out.revolutions.push_back(std::move(*last));
  out.counters = stream.counters();
  out.last_error = stream.last_error();
  return out;
}

TEST(Vlp16RealCaptureTest, DecodesWithSaneGeometry) {
  const Decoded d = decode_file(kData + "/vlp16_real_84packets.pcap");
  EXPECT_EQ(d.counters.data_packets, 84u);
  EXPECT_EQ(d.counters.drops(), 0u);
  EXPECT_EQ(d.counters.product_id, kProductVlp16);
  EXPECT_EQ(d.counters.return_mode, 0x37);
  ASSERT_FALSE(d.revolutions.empty());
  std::set<int> elevations;
  std::bitset<360> azimuths;
  std::size_t points = 0;
  for (const Revolution& r : d.revolutions) {
    for (const LidarPoint& p : r.points) {
      ++points;
      const double horizontal = std::hypot(p.x_m, p.y_m);
      const double elevation = std::atan2(p.z_m, horizontal) * 180.0 / M_PI;
      elevations.insert(static_cast<int>(std::lround(elevation)));
      EXPECT_NEAR(std::sqrt(horizontal * horizontal + p.z_m * p.z_m), p.distance_m, 1e-3);
      EXPECT_GT(p.distance_m, 0.0f);
      EXPECT_LT(p.distance_m, 40.0f);  // an indoor capture
      EXPECT_GE(p.azimuth_deg, 0.0f);
      EXPECT_LT(p.azimuth_deg, 360.0f);
      azimuths.set(static_cast<std::size_t>(p.azimuth_deg) % 360);
    }
  }
  EXPECT_EQ(points, d.counters.points);
  EXPECT_GT(points, 84u * 300u);  // most records of an indoor scan return
  const std::set<int> table = {-15, -13, -11, -9, -7, -5, -3, -1, 1, 3, 5, 7, 9, 11, 13, 15};
  EXPECT_EQ(elevations, table);
  EXPECT_GE(azimuths.count(), 359u);  // 1.1 revolutions cover the full turn
}

TEST(Vlp16RealCaptureTest, RefusesHdl32eNamingTheProduct) {
  const Decoded d = decode_file(kData + "/hdl32e_real_100packets.pcap");
  EXPECT_EQ(d.counters.data_packets, 0u);
  EXPECT_TRUE(d.revolutions.empty());
  EXPECT_EQ(d.counters.errors[static_cast<std::size_t>(DecodeError::kUnsupportedProduct)], 84u);
  EXPECT_NE(d.last_error.find("HDL-32E"), std::string::npos) << d.last_error;
  EXPECT_NE(d.last_error.find("0x21"), std::string::npos) << d.last_error;
}

TEST(Vlp16CodecTest, EncodeThenDecodeIsIdentity) {
  test::SynthSensor sensor;
  sensor.distance = 1234;
  const DataPacket in = sensor.next();
  std::array<std::uint8_t, kDataPacketBytes> bytes{};
  encode_data_packet(in, bytes.data());
  DataPacket out;
  ASSERT_EQ(decode_data_packet(bytes.data(), bytes.size(), out), DecodeError::kNone);
  EXPECT_EQ(out.azimuth_cdeg, in.azimuth_cdeg);
  EXPECT_EQ(out.distance, in.distance);
  EXPECT_EQ(out.reflectivity, in.reflectivity);
  EXPECT_EQ(out.timestamp_us, in.timestamp_us);
  EXPECT_EQ(out.product_id, kProductVlp16);
}

TEST(Vlp16CodecTest, FiringOffsetsFollowManualSection94) {
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::kStrongest, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::kStrongest, 0, 15), 15 * 2.304);
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::kStrongest, 0, 16), 55.296);
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::kStrongest, 11, 31), 23 * 55.296 + 15 * 2.304);
  // Dual: block pairs fire together.
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::kDual, 1, 0), 0.0);
  EXPECT_DOUBLE_EQ(firing_offset_us(ReturnMode::kDual, 3, 16), 3 * 55.296);
}

TEST(Vlp16CodecTest, InterpolatesAzimuthPerSequenceAndLaser) {
  test::SynthSensor sensor;
  sensor.azimuth_cdeg = 1000;
  const DataPacket packet = sensor.next();
  UnpackedPacket out;
  unpack(packet, *laser_table(kProductVlp16), 0, out);
  ASSERT_EQ(out.sequences.size(), 24u);
  ASSERT_EQ(out.points.size(), 384u);
  const double rate = sensor.rate_cdeg_per_us();  // 600 RPM: 0.036 cdeg/µs
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    const std::size_t sequence = i / 16, laser = i % 16;
    const double t_us = static_cast<double>(sequence) * kSequenceUs + static_cast<double>(laser) * kFiringIntervalUs;
    EXPECT_NEAR(out.points[i].azimuth_deg, (1000 + rate * t_us) / 100.0, 0.006) << i;
    EXPECT_EQ(out.points[i].stamp_ns, std::llround(t_us * 1000.0));
    EXPECT_EQ(out.points[i].laser, laser);
  }
  EXPECT_NEAR(out.sequences[1].azimuth_cdeg - out.sequences[0].azimuth_cdeg, rate * kSequenceUs, 0.5);
  EXPECT_EQ(out.duration_ns, std::llround(24 * kSequenceUs * 1000));
}

TEST(Vlp16CodecTest, RingsRunBottomToTop) {
  const LaserTable& t = *laser_table(kProductVlp16);
  for (std::size_t a = 0; a < kLasers; ++a) {
    for (std::size_t b = 0; b < kLasers; ++b) {
      if (t.ring[a] < t.ring[b]) {
        EXPECT_LT(t.elevation_deg[a], t.elevation_deg[b]);
      }
    }
  }
  EXPECT_EQ(laser_table(kProductHdl32e), nullptr);
  EXPECT_NE(laser_table(kProductPuckHiRes), nullptr);
}

TEST(Vlp16CodecTest, DualReturnKeepsBothAndRemovesDuplicates) {
  test::SynthSensor sensor;
  sensor.mode = ReturnMode::kDual;
  sensor.distance = 2000;         // last
  sensor.second_distance = 1000;  // strongest, nearer
  DataPacket packet = sensor.next();
  // Record 3 of pair 0 saw a single return: identical data in both blocks.
  packet.distance[1][3] = packet.distance[0][3];
  packet.reflectivity[1][3] = packet.reflectivity[0][3];
  std::array<std::uint8_t, kDataPacketBytes> bytes{};
  encode_data_packet(packet, bytes.data());
  DataPacket decoded;
  ASSERT_EQ(decode_data_packet(bytes.data(), bytes.size(), decoded), DecodeError::kNone);
  UnpackedPacket out;
  unpack(decoded, *laser_table(kProductVlp16), 0, out);
  EXPECT_EQ(out.sequences.size(), 12u);
  EXPECT_EQ(out.points.size(), 2u * 192u - 1u);
  std::size_t both = 0, last = 0, strongest = 0;
  for (const LidarPoint& p : out.points) {
    if (p.return_kind == ReturnKind::kStrongestAndLast) {
      ++both;
      EXPECT_NEAR(p.distance_m, 4.0, 1e-6);
    } else if (p.return_kind == ReturnKind::kLast) {
      ++last;
      EXPECT_NEAR(p.distance_m, 4.0, 1e-6);
    } else {
      ++strongest;
      EXPECT_NEAR(p.distance_m, 2.0, 1e-6);
    }
  }
  EXPECT_EQ(both, 1u);
  EXPECT_EQ(last, 191u);
  EXPECT_EQ(strongest, 191u);
  // Both returns of a pulse share its firing time.
  EXPECT_EQ(out.points[0].stamp_ns, out.points[1].stamp_ns);
}

TEST(Vlp16CodecTest, DualPacketWhosePairsDisagreeIsRefused) {
  test::SynthSensor sensor;
  sensor.mode = ReturnMode::kDual;
  DataPacket packet = sensor.next();
  packet.azimuth_cdeg[5] = static_cast<std::uint16_t>(packet.azimuth_cdeg[5] + 20);
  std::array<std::uint8_t, kDataPacketBytes> bytes{};
  encode_data_packet(packet, bytes.data());
  DataPacket decoded;
  EXPECT_EQ(decode_data_packet(bytes.data(), bytes.size(), decoded), DecodeError::kBadAzimuth);
}

TEST(Vlp16PositionTest, RoundTripsTimestampPpsAndGprmc) {
  PositionPacket in;
  in.timestamp_us = 1'234'567'890u;
  in.pps_status = 2;
  in.nmea = make_gprmc(1'767'268'800LL * kNsPerS + 345 * kNsPerS, 53.2284, -0.5478);  // 2026-01-01 12:05:45
  std::array<std::uint8_t, kPositionPacketBytes> bytes{};
  encode_position_packet(in, bytes.data());
  PositionPacket out;
  ASSERT_EQ(decode_position_packet(bytes.data(), bytes.size(), out), DecodeError::kNone);
  EXPECT_EQ(out.timestamp_us, in.timestamp_us);
  EXPECT_EQ(out.pps_status, 2);
  EXPECT_EQ(out.nmea, in.nmea);
  ASSERT_TRUE(out.gprmc.has_value()) << out.nmea;
  EXPECT_TRUE(out.gprmc->valid);
  EXPECT_EQ(out.gprmc->hour, 12);
  EXPECT_EQ(out.gprmc->minute, 5);
  EXPECT_NEAR(out.gprmc->second, 45.0, 1e-9);
  EXPECT_EQ(out.gprmc->year, 2026);
  EXPECT_EQ(out.gprmc->month, 1);
  EXPECT_EQ(out.gprmc->day, 1);
  EXPECT_NEAR(out.gprmc->latitude_deg, 53.2284, 1e-4);
  EXPECT_NEAR(out.gprmc->longitude_deg, -0.5478, 1e-4);
}

TEST(Vlp16PositionTest, RejectsBadChecksumAndMalformedSentences) {
  const std::string good = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
  ASSERT_TRUE(parse_gprmc(good).has_value());
  EXPECT_NEAR(parse_gprmc(good)->latitude_deg, 48.1173, 1e-4);
  std::string bad = good;
  bad[20] = '9';
  EXPECT_FALSE(parse_gprmc(bad).has_value());
  EXPECT_FALSE(parse_gprmc("$GPRMC*00").has_value());
  EXPECT_FALSE(parse_gprmc("").has_value());
  EXPECT_FALSE(parse_gprmc("$GPRMC,1,A,,,,,,,,*").has_value());
}

}  // namespace
}  // namespace motl::vlp16
