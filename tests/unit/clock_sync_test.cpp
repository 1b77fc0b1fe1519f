#include <gtest/gtest.h>

#include "motl/core/clock_sync.hpp"

namespace motl {
namespace {

constexpr TimeNs kNoon = 1'767'268'800LL * kNsPerS;  // 2026-01-01 12:00:00 UTC

TEST(ResolveHourTest, PlacesMicrosecondsInTheNearestHour) {
  EXPECT_EQ(resolve_hour(10'000'000u, kNoon + 10 * kNsPerS), kNoon + 10 * kNsPerS);
  // Host just past the hour, sensor still before it: the previous hour.
  EXPECT_EQ(resolve_hour(3'599'900'000u, kNoon + 50 * kNsPerMs), kNoon - 100 * kNsPerMs);
  // Host just before the hour, sensor already past it: the next hour.
  EXPECT_EQ(resolve_hour(100'000u, kNoon - 50 * kNsPerMs), kNoon + 100 * kNsPerMs);
}

TEST(CounterUnwrapperTest, CountsWrapsAndToleratesSmallReordering) {
  CounterUnwrapper u(1000);
  EXPECT_EQ(u.unwrap(990), 990);
  EXPECT_EQ(u.unwrap(5), 1005);
  EXPECT_EQ(u.unwrap(995), 995);  // a straggler from before the wrap
  EXPECT_EQ(u.unwrap(10), 1010);
  EXPECT_EQ(u.unwrap(8), 1008);   // small step back: no wrap
  EXPECT_EQ(u.unwrap(999), 999);
  EXPECT_EQ(u.unwrap(3), 1003);
  EXPECT_EQ(u.unwrap(400), 1400);
  EXPECT_EQ(u.unwrap(900), 1900);
  EXPECT_EQ(u.unwrap(2), 2002);
}

TEST(OffsetEstimatorTest, TakesTheMinimumDelayAndFollowsDrift) {
  OffsetEstimator e(1 * kNsPerS);
  EXPECT_FALSE(e.estimate().has_value());
  // Delays between 1 and 5 ms; the estimate is the smallest.
  for (int i = 0; i < 100; ++i) {
    const TimeNs sensor = i * 10 * kNsPerMs;
    e.update(sensor, sensor + 1'000'000 + (i * 7919 % 5) * 1'000'000);
  }
  EXPECT_EQ(*e.estimate(), 1'000'000);
  // Now the host clock runs 100 ppm fast: the estimate follows within the window.
  TimeNs last = 0;
  for (int i = 100; i < 1100; ++i) {
    const TimeNs sensor = i * 10 * kNsPerMs;
    const TimeNs drift = (sensor - kNsPerS) / 10'000;
    last = e.update(sensor, sensor + 1'000'000 + drift + (i % 3) * 500'000);
  }
  const TimeNs final_drift = (1099 * 10 * kNsPerMs - kNsPerS) / 10'000;
  EXPECT_NEAR(static_cast<double>(last), static_cast<double>(1'000'000 + final_drift), 150'000);
}

TEST(OffsetEstimatorTest, KeepsSensorIntervalsWhenTheDataArriveTenTimesFast) {
  // A recording replayed at 10x: 60 s of sensor time arrive in 6 s of host time.
  OffsetEstimator e(10 * kNsPerS);
  const TimeNs host0 = 1'000 * kNsPerS;
  TimeNs first_stamp = 0, last_stamp = 0;
  for (int i = 0; i <= 6100; ++i) {
    const TimeNs sensor = i * 10 * kNsPerMs;
    const TimeNs host = host0 + sensor / 10 + 2 * kNsPerMs;
    const TimeNs stamp = sensor + e.update(sensor, host);
    if (i == 100) first_stamp = stamp;  // after the settling budget (50 ms) is spent
    last_stamp = stamp;
  }
  // Stamps span the 60 s of sensor time, not the 6 s of arrival: the slew pulled towards the
  // arrival pace only until the sensor was 1 s ahead of its mapping (0.1 s of sensor time after
  // the first stamp here, 200 ppm of it), then the estimate held.
  const double span_s = static_cast<double>(last_stamp - first_stamp) / 1e9;
  EXPECT_NEAR(span_s, 60.0, 0.2 * OffsetEstimator::kDefaultMaxSlewPpm * 1e-6);
  // The target (what a plain minimum would use) followed the arrival pace.
  EXPECT_LT(*e.target(), *e.estimate() - 50 * kNsPerS);
}

// Hours of a 3x replay: the stamps keep the recording's own schedule. Slewing on at 200 ppm
// would put them 1 s behind it after 5,000 s of sensor time, where odometry stamped on that
// schedule is refused as from the future (motld's bound is 1 s).
TEST(OffsetEstimatorTest, ThreeTimesFastForThreeHoursKeepsTheRecordingsSchedule) {
  OffsetEstimator e;
  const TimeNs host0 = 1'000 * kNsPerS;
  const TimeNs first = e.update(0, host0 + kNsPerMs);
  TimeNs last = 0;
  const TimeNs end = 3 * 3600 * kNsPerS;
  for (TimeNs sensor = 10 * kNsPerMs; sensor <= end; sensor += 10 * kNsPerMs)
    last = e.update(sensor, host0 + sensor / 3 + kNsPerMs + (sensor / kNsPerMs % 7) * 100 * kNsPerUs);
  // Off the schedule by the settling budget (the first sample may have come late) and the slew
  // of the first second, not by 200 ppm of three hours (2.16 s).
  EXPECT_LT(static_cast<double>(first - last), OffsetEstimator::kDefaultSettleNs + 1e6);
  EXPECT_GE(first, last);
}

TEST(OffsetEstimatorTest, ALateFirstSampleSettlesAtOnceThenTheSlewRateHolds) {
  OffsetEstimator e(1 * kNsPerS, 100.0, 20 * kNsPerMs);
  e.update(0, 50 * kNsPerMs);  // the first sample came late: 50 ms
  // The settling budget (20 ms here) is spent at once.
  EXPECT_EQ(e.update(10 * kNsPerMs, 11 * kNsPerMs), 30 * kNsPerMs - 1000);
  TimeNs last = 0;
  for (int i = 2; i <= 1000; ++i) last = e.update(i * 10 * kNsPerMs, i * 10 * kNsPerMs + kNsPerMs);
  // Then 10 s at 100 ppm: 1 ms closer.
  EXPECT_NEAR(static_cast<double>(last), 29.0 * 1e6, 1e4);
  e.reset();
  EXPECT_FALSE(e.estimate().has_value());
  EXPECT_EQ(e.update(20 * kNsPerS, 20 * kNsPerS + kNsPerMs), kNsPerMs);  // a reset takes the next sample as is
}

// Live: the data keep pace with the host, the lead is zero whatever the transport delay.
TEST(DataTimelineTest, LiveDataHaveNoLead) {
  DataTimeline t;
  EXPECT_EQ(t.lead_at(123 * kNsPerS), 0);  // nothing observed yet
  const TimeNs host0 = 1'000 * kNsPerS;
  for (int i = 0; i < 2000; ++i) {
    const TimeNs host = host0 + TimeNs{i} * 1'327'000;      // a VLP-16 packet every 1.327 ms
    t.observe(host - 300 * kNsPerUs, host, host + 20 * kNsPerUs);  // stamped 0.3 ms before it arrived
    EXPECT_EQ(t.lead_at(host + 50 * kNsPerUs), 0);
  }
  EXPECT_NEAR(t.rate(), 1.0, 1e-6);
}

// A replay at 10x: the stamps run ten times fast. The lead at any moment is what the newest
// packet's stamp, carried on at the measured rate, says the data time is, however long ago (up to
// the extrapolation bound) the packet was observed.
TEST(DataTimelineTest, AFastReplaysLeadIsExtrapolatedBetweenPackets) {
  DataTimeline t;
  const TimeNs host0 = 1'000 * kNsPerS;
  const auto data_at = [&](TimeNs host) { return host0 + 10 * (host - host0); };  // stamps at 10x
  TimeNs host = host0;
  for (int i = 0; i < 10000; ++i, host += 133 * kNsPerUs) t.observe(data_at(host), host, host);
  EXPECT_NEAR(t.rate(), 10.0, 1e-3);
  const TimeNs last = host - 133 * kNsPerUs;
  for (const TimeNs later : {TimeNs{0}, 2 * kNsPerMs, 40 * kNsPerMs}) {
    const TimeNs now = last + later;
    EXPECT_NEAR(static_cast<double>(t.lead_at(now)), static_cast<double>(data_at(now) - now), 1e5)  // 0.1 ms
        << later;
  }
  // The reference went quiet: no extrapolation past 100 ms; the lead then decays with host time.
  const TimeNs held = t.lead_at(last + 100 * kNsPerMs);
  EXPECT_EQ(t.lead_at(last + 600 * kNsPerMs), held - 500 * kNsPerMs);
  EXPECT_EQ(t.lead_at(last + 3600 * kNsPerS), 0);
}

// A busy machine: the observing thread runs 300 ms behind the packets' arrival. The packets that
// arrived meanwhile are still queued, not missing: the lead is extrapolated over the backlog too.
TEST(DataTimelineTest, AnObserverBehindItsQueueStillGivesTheLead) {
  DataTimeline t;
  const TimeNs host0 = 1'000 * kNsPerS;
  const auto data_at = [&](TimeNs host) { return host0 + 10 * (host - host0); };
  TimeNs host = host0;
  for (int i = 0; i < 10000; ++i, host += 133 * kNsPerUs) t.observe(data_at(host), host, host + 300 * kNsPerMs);
  const TimeNs last = host - 133 * kNsPerUs;
  const TimeNs now = last + 350 * kNsPerMs;
  EXPECT_NEAR(static_cast<double>(t.lead_at(now)), static_cast<double>(data_at(now) - now), 1e5);
}

// The rate comes from a first host interval of 0.1 s, then intervals of at least 1 s; a silence
// longer than 5 s starts over and keeps the rate measured before it until the new one is measured
// (a restarted replay does not produce a rate from two timelines).
TEST(DataTimelineTest, ASilenceKeepsTheRateMeasuredBeforeIt) {
  DataTimeline t;
  TimeNs host = 0;
  for (int i = 0; i < 300; ++i, host += 10 * kNsPerMs) t.observe(host * 4, host, host);
  EXPECT_NEAR(t.rate(), 4.0, 1e-9);
  host += 60 * kNsPerS;
  t.observe(5 * kNsPerS, host, host);  // a new timeline, far behind
  EXPECT_NEAR(t.rate(), 4.0, 1e-9);
  for (int i = 0; i < 20; ++i) t.observe(5 * kNsPerS + i * 10 * kNsPerMs, host + i * 10 * kNsPerMs, host + i * 10 * kNsPerMs);
  EXPECT_NEAR(t.rate(), 1.0, 1e-9);
}

// A sender that falls behind (a busy replay) sends what is due in bursts: all but the last packet
// of a burst arrive late, which would put the data time earlier. The least-delayed packet of the
// last 0.2 s gives it. 10x, bursts 0-30 ms apart.
TEST(DataTimelineTest, LatePacketsDoNotPullTheLeadBack) {
  DataTimeline t;
  const TimeNs host0 = 1'000 * kNsPerS;
  const auto data_at = [&](TimeNs host) { return host0 + 10 * (host - host0); };
  std::uint64_t lcg = 12345;
  TimeNs due = host0, burst = host0;
  int checks = 0;
  while (due < host0 + 3 * kNsPerS) {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    burst += static_cast<TimeNs>((lcg >> 33) % (30 * kNsPerMs));
    for (; due <= burst; due += 133 * kNsPerUs) t.observe(data_at(due), burst, burst);
    if (burst > host0 + kNsPerS) {
      EXPECT_NEAR(static_cast<double>(t.lead_at(burst)), static_cast<double>(data_at(burst) - burst), 3e6);  // 3 ms
      ++checks;
    }
  }
  EXPECT_GT(checks, 100);
  EXPECT_NEAR(t.rate(), 10.0, 0.5);
}

TEST(TimelineRestartTest, OnlyAStepBackBeyondTheBoundStartsANewTimeline) {
  TimelineRestart r(kNsPerS);
  EXPECT_FALSE(r.observe(100 * kNsPerS));
  EXPECT_FALSE(r.observe(101 * kNsPerS));
  EXPECT_FALSE(r.observe(101 * kNsPerS - 900 * kNsPerMs));  // within the bound: not a new timeline
  EXPECT_FALSE(r.observe(102 * kNsPerS));
  EXPECT_TRUE(r.observe(84 * kNsPerS));   // 18 s back: a recording replayed again at 10x
  EXPECT_FALSE(r.observe(84 * kNsPerS + 100 * kNsPerMs));  // the new timeline goes on
  EXPECT_FALSE(r.observe(90 * kNsPerS));
  EXPECT_TRUE(r.observe(10 * kNsPerS));   // and again
}

}  // namespace
}  // namespace motl
