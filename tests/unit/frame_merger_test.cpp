#include "motl/core/frame_merger.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace motl {
namespace {

DetectionFrame frame(DetectorId detector, TimeNs stamp_ms) {
  DetectionFrame f;
  f.detector = detector;
  f.stamp_ns = stamp_ms * kNsPerMs;
  return f;
}

std::vector<TimeNs> drain(FrameMerger& m) {
  std::vector<TimeNs> out;
  while (auto f = m.pop()) out.push_back(f->stamp_ns / kNsPerMs);
  return out;
}

TEST(FrameMergerTest, ReleasesInStampOrderOnceTheOtherDetectorHasPassed) {
  FrameMergerOptions o;
  o.reorder_window_ns = 250 * kNsPerMs;
  FrameMerger m(o);
  // Legs at 40 Hz arrive at once; the 3D frame of 100 ms comes out of clustering later.
  m.add(frame(DetectorId::kLidar3d, 0));
  for (TimeNs t = 0; t <= 100; t += 25) m.add(frame(DetectorId::kLegs2d, t));
  // 3D frame 0 and legs 0 go (the legs frame at 0 ties: the 3D frame has passed 0).
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{0, 0}));
  m.add(frame(DetectorId::kLidar3d, 100));
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{25, 50, 75, 100, 100}));
  EXPECT_EQ(m.queued(), 0u);
}

TEST(FrameMergerTest, AStalledDetectorHoldsBackOnlyForTheReorderWindow) {
  FrameMergerOptions o;
  o.reorder_window_ns = 250 * kNsPerMs;
  FrameMerger m(o);
  m.add(frame(DetectorId::kLegs2d, 0));
  m.add(frame(DetectorId::kLidar3d, 0));
  EXPECT_EQ(drain(m).size(), 2u);
  // The 3D pipeline stalls: legs frames wait until they are older than the window.
  for (TimeNs t = 25; t <= 250; t += 25) m.add(frame(DetectorId::kLegs2d, t));
  EXPECT_TRUE(drain(m).empty());
  m.add(frame(DetectorId::kLegs2d, 310));
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{25, 50}));
  // A 3D frame that now comes in before the last released one is late.
  EXPECT_FALSE(m.add(frame(DetectorId::kLidar3d, 40)));
  EXPECT_EQ(m.counters().late[static_cast<std::size_t>(DetectorId::kLidar3d)], 1u);
  EXPECT_TRUE(m.add(frame(DetectorId::kLidar3d, 100)));
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{75, 100, 100}));
}

TEST(FrameMergerTest, ADetectorThatWentQuietHoldsNothingBack) {
  FrameMergerOptions o;
  o.reorder_window_ns = 250 * kNsPerMs;
  o.idle_after_ns = 1 * kNsPerS;
  FrameMerger m(o);
  m.add(frame(DetectorId::kLegs2d, 0));
  m.add(frame(DetectorId::kLidar3d, 0));
  drain(m);
  // The Hokuyo is unplugged: after a second of 3D frames they pass without waiting.
  std::vector<TimeNs> released;
  for (TimeNs t = 100; t <= 3000; t += 100) {
    m.add(frame(DetectorId::kLidar3d, t));
    for (TimeNs s : drain(m)) released.push_back(s);
  }
  ASSERT_FALSE(released.empty());
  EXPECT_EQ(released.back(), 3000);  // released as it came, not a window later
  EXPECT_EQ(m.queued(), 0u);
}

TEST(FrameMergerTest, ADetectorNeverSeenDoesNotBlockAndPopAnyEmptiesTheQueues) {
  FrameMergerOptions o;
  o.reorder_window_ns = 250 * kNsPerMs;
  FrameMerger m(o);
  m.add(frame(DetectorId::kLidar3d, 0));
  m.add(frame(DetectorId::kLidar3d, 100));
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{0, 100}));
  m.add(frame(DetectorId::kLegs2d, 150));
  m.add(frame(DetectorId::kLidar3d, 200));
  // Legs 150 waits for nothing (3D is at 200); 3D 200 waits for the legs to pass 200.
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{150}));
  auto last = m.pop_any();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->stamp_ns, 200 * kNsPerMs);
  EXPECT_FALSE(m.pop_any().has_value());
}

TEST(FrameMergerTest, AFullQueueReleasesItsOldestAndCountsIt) {
  FrameMergerOptions o;
  o.max_queued_per_detector = 4;
  o.reorder_window_ns = 100 * kNsPerS;
  FrameMerger m(o);
  m.add(frame(DetectorId::kLidar3d, 0));
  m.add(frame(DetectorId::kLegs2d, 0));
  drain(m);
  for (TimeNs t = 10; t <= 60; t += 10) m.add(frame(DetectorId::kLegs2d, t));
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{10, 20}));
  EXPECT_EQ(m.counters().overflow[static_cast<std::size_t>(DetectorId::kLegs2d)], 2u);
  EXPECT_EQ(m.queued(), 4u);
}

TEST(FrameMergerTest, AnExpectedDetectorHoldsBackFromTheStartUntilItGoesQuiet) {
  FrameMergerOptions o;
  o.reorder_window_ns = 250 * kNsPerMs;
  o.idle_after_ns = 1 * kNsPerS;
  o.expected[static_cast<std::size_t>(DetectorId::kLidar3d)] = true;
  FrameMerger m(o);
  // Legs frames come first; the 3D pipeline's first frame (stamp 0) is still being clustered.
  for (TimeNs t = 0; t <= 150; t += 25) m.add(frame(DetectorId::kLegs2d, t));
  EXPECT_TRUE(drain(m).empty());
  EXPECT_TRUE(m.add(frame(DetectorId::kLidar3d, 0)));  // not late
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{0, 0}));
  // A 3D pipeline that never delivers again holds back only until it counts as quiet.
  for (TimeNs t = 175; t <= 1500; t += 25) m.add(frame(DetectorId::kLegs2d, t));
  const std::vector<TimeNs> released = drain(m);
  ASSERT_FALSE(released.empty());
  EXPECT_EQ(released.back(), 1500);
  EXPECT_EQ(m.queued(), 0u);
}

// A detector whose own stamps step back (its frame 400 queued behind its 500): once 500 is
// released, 400 can only be late. It is counted, never released, and the order holds.
TEST(FrameMergerTest, AFrameBehindAReleasedPredecessorOfItsOwnIsLateNotReleased) {
  FrameMergerOptions o;
  o.reorder_window_ns = 250 * kNsPerMs;
  FrameMerger m(o);
  m.add(frame(DetectorId::kLidar3d, 500));
  m.add(frame(DetectorId::kLidar3d, 400));
  m.add(frame(DetectorId::kLidar3d, 600));
  for (TimeNs t = 450; t <= 700; t += 25) m.add(frame(DetectorId::kLegs2d, t));
  std::vector<TimeNs> released = drain(m);
  while (auto f = m.pop_any()) released.push_back(f->stamp_ns / kNsPerMs);
  for (std::size_t i = 1; i < released.size(); ++i) EXPECT_LE(released[i - 1], released[i]) << i;
  EXPECT_EQ(std::count(released.begin(), released.end(), 400), 0);
  EXPECT_EQ(std::count(released.begin(), released.end(), 600), 2);  // the 3D frame and the legs'
  EXPECT_EQ(m.counters().late[static_cast<std::size_t>(DetectorId::kLidar3d)], 1u);
  EXPECT_EQ(m.counters().released + 1, m.counters().added[0] + m.counters().added[1] + m.counters().added[2]);
  EXPECT_EQ(m.queued(), 0u);
}

TEST(FrameMergerTest, ARestartedTimelineTakesFramesBeforeTheLastReleased) {
  FrameMerger m;
  m.add(frame(DetectorId::kLidar3d, 20'000));
  ASSERT_TRUE(m.pop_any().has_value());
  EXPECT_FALSE(m.add(frame(DetectorId::kLidar3d, 2'000)));  // late: before the last released
  EXPECT_EQ(m.counters().late[static_cast<std::size_t>(DetectorId::kLidar3d)], 1u);
  m.restart_timeline();
  EXPECT_TRUE(m.add(frame(DetectorId::kLidar3d, 2'000)));
  EXPECT_TRUE(m.add(frame(DetectorId::kLidar3d, 2'100)));
  EXPECT_EQ(drain(m), (std::vector<TimeNs>{2'000, 2'100}));
  EXPECT_EQ(m.counters().late[static_cast<std::size_t>(DetectorId::kLidar3d)], 1u);  // counters go on
  EXPECT_EQ(m.counters().released, 3u);
}

}  // namespace
}  // namespace motl
