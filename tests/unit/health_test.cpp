// The health judgement of motld's stages: a stage whose input flows but which produces nothing
// is a fault, a silent sensor is degraded, and the report only changes when a problem starts or
// ends.

#include "motl/daemon/health.hpp"

#include <gtest/gtest.h>

namespace motl::daemon {
namespace {

using std::chrono::milliseconds;

// A healthy stream: 754 datagrams, 10 revolutions, 10 frames a second, odometry at 50 Hz.
struct Feed {
  HealthMonitor monitor{std::chrono::seconds(5)};
  HealthSample s;
  Feed() {
    s.at = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
    s.odometry_enabled = true;
  }
  // Advances `seconds` in 100 ms ticks, each tick adding what `tick` says; returns the last report.
  template <typename Tick>
  HealthReport run(double seconds, Tick tick) {
    HealthReport r;
    for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
      s.at += milliseconds(100);
      tick(s);
      r = monitor.update(s);
    }
    return r;
  }
};

void healthy(HealthSample& s) {
  s.datagrams += 75;
  s.revolutions += 1;
  s.revolutions_processed += 1;
  s.frames_tracked += 1;
  s.odometry_received += 5;
}

TEST(HealthMonitorTest, AHealthyStreamIsOk) {
  Feed f;
  const HealthReport r = f.run(20, healthy);
  EXPECT_EQ(r.state, HealthState::kOk);
  EXPECT_TRUE(r.problems.empty());
}

TEST(HealthMonitorTest, ASilentSensorIsDegradedNotAFault) {
  Feed f;
  f.run(10, healthy);
  const HealthReport r = f.run(6, [](HealthSample& s) { s.odometry_received += 5; });
  EXPECT_EQ(r.state, HealthState::kDegraded);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("vlp16: no data"), std::string::npos) << r.problems[0];
}

// The clock-step failure seen in the field: datagrams kept arriving, every one dropped, and no
// revolution came out while the watchdog was fed.
TEST(HealthMonitorTest, DatagramsWithoutRevolutionsAreAFault) {
  Feed f;
  f.run(10, healthy);
  const HealthReport r = f.run(6, [](HealthSample& s) {
    s.datagrams += 75;
    s.odometry_received += 5;
  });
  EXPECT_EQ(r.state, HealthState::kFault);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("no revolution"), std::string::npos) << r.problems[0];
}

// The odometry-poisoning failure: frames tracked, every one without a pose.
TEST(HealthMonitorTest, FramesThatAllLackAPoseAreAFault) {
  Feed f;
  f.run(10, healthy);
  const HealthReport r = f.run(6, [](HealthSample& s) {
    healthy(s);
    s.frames_without_pose += 1;
  });
  EXPECT_EQ(r.state, HealthState::kFault);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("lacked an odometry pose"), std::string::npos) << r.problems[0];
}

TEST(HealthMonitorTest, AStageThatStopsProducingIsNamed) {
  Feed f;
  f.run(10, healthy);
  const HealthReport r = f.run(6, [](HealthSample& s) {
    s.datagrams += 75;
    s.revolutions += 1;
    s.odometry_received += 5;
  });
  EXPECT_EQ(r.state, HealthState::kFault);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("detection:"), std::string::npos) << r.problems[0];
}

// Odometry that stops is a silent sensor (degraded); odometry that flows but is refused, every
// message (stamps on another clock, a hostile sender), is a stage producing nothing: a fault.
TEST(HealthMonitorTest, OdometryEveryMessageOfWhichIsRefusedIsAFault) {
  Feed f;
  f.run(10, healthy);
  const auto without_odometry = [](HealthSample& s) {
    healthy(s);
    s.odometry_received -= 5;
  };
  HealthReport r = f.run(6, without_odometry);
  EXPECT_EQ(r.state, HealthState::kDegraded);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("odometry: no message accepted"), std::string::npos) << r.problems[0];
  r = f.run(6, [&](HealthSample& s) {
    without_odometry(s);
    s.odometry_refused += 5;
  });
  EXPECT_EQ(r.state, HealthState::kFault);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("odometry: messages but every one refused"), std::string::npos) << r.problems[0];
  // Some refused among accepted ones: counted in /status, not a health problem.
  EXPECT_EQ(f.run(6, [](HealthSample& s) {
              healthy(s);
              s.odometry_refused += 1;
            }).state,
            HealthState::kOk);
}

TEST(HealthMonitorTest, TheReportIsStableWhileAProblemLastsAndClearsWhenItEnds) {
  Feed f;
  f.run(10, healthy);
  const auto silent = [](HealthSample& s) { s.odometry_received += 5; };
  const HealthReport first = f.run(6, silent);
  const HealthReport later = f.run(3, silent);
  EXPECT_EQ(first, later);  // unchanged: logged once
  EXPECT_EQ(f.run(6, healthy).state, HealthState::kOk);
}

TEST(HealthMonitorTest, AnAbsentHokuyoIsDegradedAndTheLegStageIsWatched) {
  Feed f;
  f.s.hokuyo_enabled = true;
  f.s.legs_enabled = true;
  auto with_legs = [](HealthSample& s) {
    healthy(s);
    s.hokuyo_scans += 4;
    s.leg_scans += 4;
  };
  EXPECT_EQ(f.run(10, with_legs).state, HealthState::kOk);
  // Unplugged: the 3D loop goes on, the report says the Hokuyo is gone.
  HealthReport r = f.run(6, healthy);
  EXPECT_EQ(r.state, HealthState::kDegraded);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("hokuyo: no scan"), std::string::npos) << r.problems[0];
  // Scans arrive but the leg detector stopped: a fault, named.
  r = f.run(6, [](HealthSample& s) {
    healthy(s);
    s.hokuyo_scans += 4;
  });
  EXPECT_EQ(r.state, HealthState::kFault);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("legs:"), std::string::npos) << r.problems[0];
  EXPECT_EQ(f.run(6, with_legs).state, HealthState::kOk);
}

TEST(HealthMonitorTest, AnAbsentXtionIsDegradedAndTheUpperBodyStageIsWatched) {
  Feed f;
  f.s.xtion_enabled = true;
  f.s.upper_body_enabled = true;
  auto with_camera = [](HealthSample& s) {
    healthy(s);
    s.xtion_frames += 3;
    s.depth_frames += 3;
  };
  EXPECT_EQ(f.run(10, with_camera).state, HealthState::kOk);
  HealthReport r = f.run(6, healthy);  // unplugged: the other sensors go on
  EXPECT_EQ(r.state, HealthState::kDegraded);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("xtion: no depth frame"), std::string::npos) << r.problems[0];
  r = f.run(6, [](HealthSample& s) {
    healthy(s);
    s.xtion_frames += 3;
  });
  EXPECT_EQ(r.state, HealthState::kFault);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("upper_body:"), std::string::npos) << r.problems[0];
  EXPECT_EQ(f.run(6, with_camera).state, HealthState::kOk);
}

TEST(HealthMonitorTest, NothingIsJudgedBeforeAWholeWindow) {
  Feed f;
  EXPECT_EQ(f.run(4, [](HealthSample&) {}).state, HealthState::kOk);
  EXPECT_EQ(f.run(2, [](HealthSample&) {}).state, HealthState::kDegraded);
}

}  // namespace
}  // namespace motl::daemon

namespace motl::daemon {
namespace {

TEST(StalledThreadsTest, NamesTheThreadsThatHaveNotIteratedSinceTheDeadline) {
  const std::vector<ThreadHeartbeat> beats = {{"motl-vlp16-rx", 500}, {"motl-detect3d", 100}, {"motl-odometry", 99}};
  using Names = std::vector<std::string>;
  EXPECT_EQ(stalled_threads(beats, 98), Names{});
  EXPECT_EQ(stalled_threads(beats, 99), Names{"motl-odometry"});
  EXPECT_EQ(stalled_threads(beats, 100), (Names{"motl-detect3d", "motl-odometry"}));
  EXPECT_EQ(stalled_threads({}, 1000), Names{});
  // From {detect3d, odometry} to {odometry, legs}: legs stalled, detect3d recovered.
  const Names before = {"motl-detect3d", "motl-odometry"}, now = {"motl-odometry", "motl-legs"};
  EXPECT_EQ(threads_not_in(now, before), Names{"motl-legs"});
  EXPECT_EQ(threads_not_in(before, now), Names{"motl-detect3d"});
}

}  // namespace
}  // namespace motl::daemon
