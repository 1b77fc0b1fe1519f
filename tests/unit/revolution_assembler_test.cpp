// Revolution assembly: cut inside a packet, wrap-around, loss, RPM change, dual return,
// reordering and interleaved position packets.

#include <gtest/gtest.h>

#include "motl/drivers/revolution_assembler.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "vlp16_synth.hpp"

namespace motl::vlp16 {
namespace {

// Feeds `packets` packets of `sensor` through an assembler; returns the revolutions.
std::vector<Revolution> run(test::SynthSensor& sensor, RevolutionAssembler& assembler, int packets,
                            std::vector<int> lose = {}) {
  std::vector<Revolution> out;
  UnpackedPacket unpacked;
  for (int i = 0; i < packets; ++i) {
    const DataPacket packet = sensor.next();
    if (std::find(lose.begin(), lose.end(), i) != lose.end()) continue;
    const TimeNs stamp = static_cast<TimeNs>(packet.timestamp_us) * kNsPerUs;
    unpack(packet, *laser_table(kProductVlp16), stamp, unpacked);
    unpacked.sensor_ns = stamp;
    assembler.add(unpacked, out);
  }
  return out;
}

double relative_deg(double azimuth_deg, double cut_deg) {
  double r = std::fmod(azimuth_deg - cut_deg + 720.0, 360.0);
  return r;
}

TEST(RevolutionAssemblerTest, CutsAtTheConfiguredAzimuthInsideAPacket) {
  test::SynthSensor sensor;
  sensor.azimuth_cdeg = 17000;  // the first packet spans 170°..174.8°, the cut (175°) falls inside the second
  RevolutionAssembler assembler({175.0});
  const auto revolutions = run(sensor, assembler, 76 * 3);
  ASSERT_GE(revolutions.size(), 2u);
  // The first revolution ends inside packet 2; every revolution's points stay on their side.
  const Revolution& first = revolutions[0];
  EXPECT_EQ(first.packets, 2u);
  for (const Revolution& r : revolutions) {
    // Whole firing sequences only, and their laser-0 azimuths run forward from the cut.
    ASSERT_EQ(r.points.size() % 16, 0u);
    for (std::size_t i = 16; i < r.points.size(); i += 16) {
      EXPECT_GT(relative_deg(r.points[i].azimuth_deg, 175.0), relative_deg(r.points[i - 16].azimuth_deg, 175.0));
    }
  }
  const Revolution& full = revolutions[1];
  EXPECT_NEAR(relative_deg(full.points.front().azimuth_deg, 175.0), 0.0, 0.25);
  EXPECT_NEAR(relative_deg(full.points[full.points.size() - 16].azimuth_deg, 175.0), 360.0, 0.25);
  EXPECT_DOUBLE_EQ(full.completeness, 1.0);
  EXPECT_EQ(full.lost_packets, 0u);
  // 600 RPM: 0.1 s per turn; 75.35 packets worth of points.
  EXPECT_NEAR(static_cast<double>(full.end_ns - full.start_ns), 0.1e9, 0.2e6);
  EXPECT_NEAR(static_cast<double>(full.points.size()), 384 * 75.35, 384);
  EXPECT_EQ(full.index, 1u);
}

TEST(RevolutionAssemblerTest, WrapsAroundZeroWithoutSplitting) {
  test::SynthSensor sensor;
  sensor.azimuth_cdeg = 35800;  // crosses 359.99 -> 0 inside the first packet
  RevolutionAssembler assembler({180.0});
  const auto revolutions = run(sensor, assembler, 76 * 3);
  ASSERT_GE(revolutions.size(), 2u);
  EXPECT_EQ(revolutions[0].points.size() % 16, 0u);
  // The first revolution runs 358°..180°: past zero, not cut there.
  EXPECT_NEAR(revolutions[0].completeness, 182.0 / 360.0, 0.01);
  EXPECT_NEAR(revolutions[1].completeness, 1.0, 1e-9);
}

TEST(RevolutionAssemblerTest, CountsLostPacketsAndKeepsCutting) {
  test::SynthSensor sensor;
  sensor.azimuth_cdeg = 18000;
  RevolutionAssembler assembler({180.0});
  const auto revolutions = run(sensor, assembler, 76 * 4, {100, 101, 102, 120});
  EXPECT_EQ(assembler.counters().lost_packets, 4u);
  ASSERT_GE(revolutions.size(), 3u);
  std::uint32_t lost = 0;
  for (const Revolution& r : revolutions) lost += r.lost_packets;
  EXPECT_EQ(lost, 4u);
  EXPECT_EQ(revolutions[1].lost_packets, 4u);  // packets 100..120 fall into the second turn
  EXPECT_LT(revolutions[1].completeness, 0.99);
  EXPECT_GT(revolutions[1].completeness, 0.9);
  EXPECT_DOUBLE_EQ(revolutions[2].completeness, 1.0);
}

TEST(RevolutionAssemblerTest, ClosesTheRevolutionWhenAGapSpansAWholeTurn) {
  test::SynthSensor sensor;
  sensor.azimuth_cdeg = 18000;
  RevolutionAssembler assembler({180.0});
  std::vector<int> lose;
  for (int i = 30; i < 30 + 80; ++i) lose.push_back(i);  // more than one turn of packets
  const auto revolutions = run(sensor, assembler, 200, lose);
  // Without the time check the azimuth alone could not tell a turn was skipped.
  ASSERT_GE(revolutions.size(), 2u);
  EXPECT_EQ(revolutions[0].packets, 30u);
  EXPECT_EQ(assembler.counters().lost_packets, 80u);
}

TEST(RevolutionAssemblerTest, FollowsRpmChanges) {
  for (const double rpm : {300.0, 1200.0}) {
    test::SynthSensor sensor;
    sensor.rpm = 600;
    sensor.azimuth_cdeg = 18000;
    RevolutionAssembler assembler({180.0});
    auto revolutions = run(sensor, assembler, 152);
    sensor.rpm = rpm;
    const int packets = static_cast<int>(4 * 60.0 / rpm * 754);
    const auto more = run(sensor, assembler, packets);
    revolutions.insert(revolutions.end(), more.begin(), more.end());
    ASSERT_GE(revolutions.size(), 4u) << rpm;
    const Revolution& r = revolutions[revolutions.size() - 2];
    EXPECT_NEAR(static_cast<double>(r.end_ns - r.start_ns) / 1e9, 60.0 / rpm, 0.003) << rpm;
    EXPECT_DOUBLE_EQ(r.completeness, 1.0) << rpm;
    EXPECT_NEAR(static_cast<double>(r.points.size()), 384 * 754 * 60.0 / rpm, 2 * 384) << rpm;
    EXPECT_EQ(assembler.counters().lost_packets, 0u) << rpm;
  }
}

TEST(RevolutionAssemblerTest, DualReturnRevolutionsHoldBothReturns) {
  test::SynthSensor sensor;
  sensor.mode = ReturnMode::kDual;
  sensor.distance = 3000;
  sensor.second_distance = 1500;
  sensor.azimuth_cdeg = 18000;
  RevolutionAssembler assembler({180.0});
  const auto revolutions = run(sensor, assembler, 1508 / 10 * 3);
  ASSERT_GE(revolutions.size(), 2u);
  const Revolution& r = revolutions[1];
  EXPECT_DOUBLE_EQ(r.completeness, 1.0);
  EXPECT_NEAR(static_cast<double>(r.end_ns - r.start_ns), 0.1e9, 0.2e6);
  EXPECT_NEAR(static_cast<double>(r.packets), 150.7, 2.0);
  EXPECT_NEAR(static_cast<double>(r.points.size()), 2 * 384 * 75.35, 2 * 384);
  EXPECT_EQ(assembler.counters().lost_packets, 0u);
}

TEST(Vlp16StreamTest, DropsReorderedDataAndIgnoresOutOfOrderPositionPackets) {
  test::SynthSensor sensor;
  sensor.azimuth_cdeg = 18000;
  Stream stream;
  std::vector<Revolution> out;
  const TimeNs host0 = 1'767'268'800LL * kNsPerS;  // 12:00:00, sensor at 1 s past the hour
  std::vector<Datagram> packets;
  for (int i = 0; i < 76 * 3; ++i) packets.push_back(sensor.next_datagram(host0 + kNsPerS + i * 1'327'104LL));
  std::swap(packets[40], packets[41]);  // one late packet
  for (std::size_t i = 0; i < packets.size(); ++i) {
    stream.add(packets[i], out);
    if (i % 14 == 0) {
      // Position packets stamped out of order relative to the data.
      PositionPacket position;
      position.timestamp_us = static_cast<std::uint32_t>(1'000'000 + (i % 3) * 50'000);
      position.pps_status = 2;
      Datagram d;
      encode_position_packet(position, d.bytes.data());
      d.size = kPositionPacketBytes;
      d.dst_port = kDefaultPositionPort;
      EXPECT_EQ(stream.add(d, out), DecodeError::kNone);
    }
  }
  const StreamCounters& c = stream.counters();
  EXPECT_EQ(c.assembler.reordered, 1u);
  EXPECT_EQ(c.position_packets, 17u);
  EXPECT_EQ(c.pps_status, 2);
  ASSERT_GE(out.size(), 2u);
  EXPECT_EQ(out[1].lost_packets, 0u);
  EXPECT_DOUBLE_EQ(out[1].completeness, 1.0);
  // Stamps: the sensor's µs past the hour placed in the host's hour.
  EXPECT_NEAR(static_cast<double>(out[0].start_ns - (host0 + kNsPerS)), 0.0, 1e6);
}

TEST(Vlp16StreamTest, TimeStaysContinuousAcrossTheTopOfTheHour) {
  test::SynthSensor sensor;
  sensor.timestamp_us = kMicrosPerHour - 150'000.0;  // 0.15 s before the hour
  Stream stream;
  std::vector<Revolution> out;
  const TimeNs host0 = 1'767'268'800LL * kNsPerS + 3600 * kNsPerS - 150 * kNsPerMs;
  for (int i = 0; i < 76 * 4; ++i) stream.add(sensor.next_datagram(host0 + i * 1'327'104LL + 200'000), out);
  ASSERT_GE(out.size(), 3u);
  for (std::size_t i = 2; i < out.size(); ++i) {  // out[0] began mid-turn
    EXPECT_NEAR(static_cast<double>(out[i].start_ns - out[i - 1].start_ns), 0.1e9, 1e6);
  }
  EXPECT_EQ(stream.counters().assembler.lost_packets, 0u);
  EXPECT_EQ(stream.counters().assembler.reordered, 0u);
}

// Feeds `packets` packets at the sensor's own pace on the host clock from `host_ns` on.
std::size_t feed(Stream& stream, test::SynthSensor& sensor, TimeNs& host_ns, int packets, std::vector<Revolution>& out) {
  const std::size_t before = out.size();
  for (int i = 0; i < packets; ++i, host_ns += 1'327'104LL) stream.add(sensor.next_datagram(host_ns), out);
  return out.size() - before;
}

// A sensor reboot (or a recording replayed again): the sensor clock steps back by 20 minutes
// while the host clock runs on. Before the fix every later packet was "reordered" for 20 minutes.
TEST(Vlp16StreamTest, ASustainedClockStepBackResetsTheTimelineAndRevolutionsResume) {
  test::SynthSensor sensor;
  sensor.timestamp_us = 1'500'000'000.0;  // 25 min past the hour
  Stream stream;
  std::vector<Revolution> out;
  TimeNs host = 1'767'268'800LL * kNsPerS + 1'500 * kNsPerS;
  ASSERT_GE(feed(stream, sensor, host, 760, out), 9u);  // 1 s
  const std::uint64_t index_before = out.back().index;
  sensor.timestamp_us = 300'000'000.0;  // back to 5 min past the hour
  const std::size_t after = feed(stream, sensor, host, 760, out);
  const StreamCounters& c = stream.counters();
  EXPECT_EQ(c.clock_resets, 1u);
  EXPECT_EQ(c.errors[static_cast<std::size_t>(DecodeError::kOffTimeline)], 49u);  // the packets that confirmed the new timeline
  EXPECT_EQ(c.assembler.reordered, 0u);
  EXPECT_GE(after, 8u);  // data flows again within a second
  EXPECT_GT(out.back().index, index_before);  // revolution indices stay unique
  EXPECT_NE(stream.last_error().find("stepped back"), std::string::npos) << stream.last_error();
  // Stamps follow the host clock again (the offset was re-estimated), not the old mapping.
  EXPECT_NEAR(static_cast<double>(out.back().end_ns - host), 0.0, 0.2e9);
  // Every datagram accounted for.
  EXPECT_EQ(c.datagrams, c.data_packets + c.drops());
}

TEST(Vlp16StreamTest, AClockStepForwardBeyondTheBoundResetsInsteadOfCountingLoss) {
  test::SynthSensor sensor;
  Stream stream;
  std::vector<Revolution> out;
  TimeNs host = 1'767'268'800LL * kNsPerS + kNsPerS;
  feed(stream, sensor, host, 760, out);
  sensor.timestamp_us += 600e6;  // +10 minutes on the sensor, not on the host
  const std::size_t after = feed(stream, sensor, host, 760, out);
  EXPECT_EQ(stream.counters().clock_resets, 1u);
  EXPECT_EQ(stream.counters().assembler.lost_packets, 0u);
  EXPECT_GE(after, 8u);
}

// A replay at 10x into a receiver that fell behind: the kernel dropped 0.3 s of host time's
// packets, 3 s of sensor time. Measured against the host's pace that was a step forward of 2.7 s
// (50 packets later, a reset to the host clock: the data's lead gone); against the sensor clock's
// measured rate (10) it is loss. A real step forward at 10x still resets.
TEST(Vlp16StreamTest, PacketsLostAtTenTimesRealTimeAreLossNotAStepForward) {
  test::SynthSensor sensor;
  Stream stream;
  std::vector<Revolution> out;
  TimeNs host = 1'767'268'800LL * kNsPerS + kNsPerS;
  auto feed_10x = [&](int packets) {
    for (int i = 0; i < packets; ++i, host += 132'710) stream.add(sensor.next_datagram(host), out);
  };
  feed_10x(7600);  // 10 s of sensor time in 1 s
  for (int i = 0; i < 2260; ++i) sensor.next_datagram(host);  // 3 s of packets never received...
  host += 300 * kNsPerMs;                                      // ... in 0.3 s
  feed_10x(7600);
  EXPECT_EQ(stream.counters().clock_resets, 0u);
  EXPECT_EQ(stream.counters().errors[static_cast<std::size_t>(DecodeError::kOffTimeline)], 0u);
  EXPECT_GE(stream.counters().assembler.lost_packets, 2000u);
  sensor.timestamp_us += 600e6;  // +10 minutes on the sensor
  feed_10x(760);
  EXPECT_EQ(stream.counters().clock_resets, 1u);
}

// A sender that stalls for 3 s and then catches up in a burst (a loaded replay host, a buffered
// network) delivers packets late: the sensor clock did not step, so nothing is reset or dropped.
TEST(Vlp16StreamTest, ALateBurstAfterAStalledSenderIsNotAClockStep) {
  test::SynthSensor sensor;
  Stream stream;
  std::vector<Revolution> out;
  TimeNs host = 1'767'268'800LL * kNsPerS + kNsPerS;
  feed(stream, sensor, host, 300, out);
  host += 3 * kNsPerS;  // the stall
  for (int i = 0; i < 3000; ++i, host += 100'000) stream.add(sensor.next_datagram(host), out);  // the burst
  feed(stream, sensor, host, 300, out);
  const StreamCounters& c = stream.counters();
  EXPECT_EQ(c.clock_resets, 0u);
  EXPECT_EQ(c.drops(), 0u);
  EXPECT_EQ(c.data_packets, 3600u);
}

// One packet with a corrupt timestamp, and a burst of a few, never resets the timeline: they are
// counted as discontinuities and the stream goes on as before.
TEST(Vlp16StreamTest, IsolatedBadTimestampsAreDroppedWithoutAReset) {
  test::SynthSensor sensor;
  Stream stream;
  std::vector<Revolution> out;
  TimeNs host = 1'767'268'800LL * kNsPerS + kNsPerS;
  feed(stream, sensor, host, 300, out);
  for (int burst : {1, 10, 49}) {
    const double saved = sensor.timestamp_us;
    sensor.timestamp_us = 2'000'000'000.0;
    feed(stream, sensor, host, burst, out);
    sensor.timestamp_us = saved + burst * 24 * kSequenceUs;
    feed(stream, sensor, host, 100, out);
  }
  const StreamCounters& c = stream.counters();
  EXPECT_EQ(c.clock_resets, 0u);
  EXPECT_EQ(c.errors[static_cast<std::size_t>(DecodeError::kOffTimeline)], 60u);
  EXPECT_EQ(c.assembler.lost_packets, 60u);  // the sensor's packets the bad ones stood for
}

}  // namespace
}  // namespace motl::vlp16
