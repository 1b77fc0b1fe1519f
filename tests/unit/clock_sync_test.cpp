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
  // Stamps span the 60 s of sensor time (stretched by at most the slew, 200 ppm), not the 6 s
  // of arrival.
  const double span_s = static_cast<double>(last_stamp - first_stamp) / 1e9;
  EXPECT_NEAR(span_s, 60.0, 60.0 * OffsetEstimator::kDefaultMaxSlewPpm * 1e-6 + 1e-6);
  EXPECT_LT(span_s, 60.0);  // the slew did pull towards the arrival pace
  // The target (what a plain minimum would use) followed the arrival pace.
  EXPECT_LT(*e.target(), *e.estimate() - 50 * kNsPerS);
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

}  // namespace
}  // namespace motl
