// The tracker with two detectors at their own rates (3D LiDAR 10 Hz polar, legs 40 Hz
// Cartesian: the authors' multisensor configuration), merged in stamp order by FrameMerger.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "motl/core/frame_merger.hpp"
#include "motl/core/tracker.hpp"

namespace motl {
namespace {

constexpr TimeNs kT0 = 1767268800LL * kNsPerS;

struct Walker {
  Eigen::Vector2d start;
  Eigen::Vector2d velocity;
  Eigen::Vector2d at(double t_s) const { return start + velocity * t_s; }
};

// Which detector sees the walker at t.
using Visibility = bool (*)(double t_s, const Eigen::Vector2d& p);

DetectionFrame frame_at(DetectorId detector, double t_s, const std::vector<Walker>& walkers, Visibility visible,
                        std::mt19937& rng, double noise_m) {
  std::normal_distribution<double> n(0.0, noise_m);
  DetectionFrame f;
  f.detector = detector;
  f.stamp_ns = kT0 + static_cast<TimeNs>(std::llround(t_s * 1e9));
  static std::uint64_t next_cluster = 1;
  for (const Walker& w : walkers) {
    const Eigen::Vector2d p = w.at(t_s);
    if (!visible(t_s, p)) continue;
    Detection d;
    d.detector = detector;
    d.stamp_ns = f.stamp_ns;
    d.position_m = p + Eigen::Vector2d(n(rng), n(rng));
    if (detector == DetectorId::kLidar3d) {
      d.cluster_id = next_cluster++;
      d.features = std::make_shared<const FeatureVector>();
    }
    f.detections.push_back(d);
  }
  return f;
}

struct FusionRun {
  std::set<std::uint64_t> ids_seen;       // every track id alive at some point
  std::size_t max_live = 0;
  std::vector<FinishedTrack> finished;
  std::array<std::size_t, kDetectorCount> detections_on_tracks{};
};

// Feeds both detectors for `seconds`: the 3D frames reach the merger 150 ms late (clustering),
// as in motld, and the merger puts them back in order.
FusionRun run(const std::vector<Walker>& walkers, Visibility lidar_sees, Visibility legs_see, double seconds) {
  Tracker tracker;
  FrameMergerOptions merge;
  merge.expected[static_cast<std::size_t>(DetectorId::kLidar3d)] = true;
  merge.expected[static_cast<std::size_t>(DetectorId::kLegs2d)] = true;
  FrameMerger merger(merge);
  std::mt19937 rng(7);
  FusionRun r;
  std::vector<DetectionFrame> pending_3d;
  const double dt = 0.025;
  for (int k = 0; k * dt <= seconds; ++k) {
    const double t = k * dt;
    merger.add(frame_at(DetectorId::kLegs2d, t, walkers, legs_see, rng, 0.04));
    if (k % 4 == 0) pending_3d.push_back(frame_at(DetectorId::kLidar3d, t, walkers, lidar_sees, rng, 0.03));
    // 3D frames of 150 ms ago are ready now.
    while (!pending_3d.empty() && pending_3d.front().stamp_ns <= kT0 + static_cast<TimeNs>((t - 0.15) * 1e9)) {
      EXPECT_TRUE(merger.add(std::move(pending_3d.front())));
      pending_3d.erase(pending_3d.begin());
    }
    while (auto f = merger.pop()) {
      EXPECT_TRUE(tracker.process(*f).accepted);
      for (const Track& track : tracker.tracks()) r.ids_seen.insert(track.id);
      r.max_live = std::max(r.max_live, tracker.tracks().size());
    }
  }
  for (auto& f : pending_3d) merger.add(std::move(f));
  while (auto f = merger.pop_any()) tracker.process(*f);
  tracker.finish_all();
  r.finished = tracker.take_finished();
  for (const FinishedTrack& f : r.finished) {
    for (const TrackObservation& o : f.track.history) ++r.detections_on_tracks[static_cast<std::size_t>(o.detector)];
  }
  EXPECT_EQ(tracker.counters().out_of_order_frames, 0u);
  return r;
}

bool always(double, const Eigen::Vector2d&) { return true; }
bool never(double, const Eigen::Vector2d&) { return false; }
// The VLP-16 loses the person behind y > 1 m (say, a pillar), the Hokuyo sees only y > -0.5 m.
bool lidar_south(double, const Eigen::Vector2d& p) { return p.y() < 1.0; }
bool legs_north(double, const Eigen::Vector2d& p) { return p.y() > -0.5; }

TEST(TrackerFusionTest, APersonWalkingFromOneSensorsViewIntoTheOthersKeepsOneId) {
  const std::vector<Walker> walkers{{{3.0, -3.0}, {0.0, 1.2}}};
  const FusionRun r = run(walkers, lidar_south, legs_north, 5.0);
  ASSERT_EQ(r.finished.size(), 1u) << "tracks: " << r.ids_seen.size();
  EXPECT_EQ(r.ids_seen.size(), 1u);
  const Track& t = r.finished.front().track;
  // Both detectors fed the one track: 3D before the hand-over, legs after.
  EXPECT_GT(r.detections_on_tracks[static_cast<std::size_t>(DetectorId::kLidar3d)], 20u);
  EXPECT_GT(r.detections_on_tracks[static_cast<std::size_t>(DetectorId::kLegs2d)], 100u);
  EXPECT_EQ(t.history.front().detector, DetectorId::kLidar3d);
  EXPECT_EQ(t.history.back().detector, DetectorId::kLegs2d);
  EXPECT_NEAR(t.state.x(1), 0.0, 0.3);  // vx
  EXPECT_NEAR(t.state.x(3), 1.2, 0.3);  // vy
}

TEST(TrackerFusionTest, TwoSensorsSeeingOnePersonMakeOneTrack) {
  const std::vector<Walker> walkers{{{2.0, -2.0}, {0.3, 0.9}}, {{6.0, 2.0}, {-0.8, 0.0}}};
  const FusionRun r = run(walkers, always, always, 5.0);
  EXPECT_EQ(r.ids_seen.size(), 2u);
  EXPECT_EQ(r.max_live, 2u);
  ASSERT_EQ(r.finished.size(), 2u);
  for (const FinishedTrack& f : r.finished) {
    std::array<std::size_t, kDetectorCount> per{};
    for (const TrackObservation& o : f.track.history) ++per[static_cast<std::size_t>(o.detector)];
    EXPECT_GT(per[static_cast<std::size_t>(DetectorId::kLidar3d)], 30u);
    EXPECT_GT(per[static_cast<std::size_t>(DetectorId::kLegs2d)], 150u);
  }
}

TEST(TrackerFusionTest, LegsAloneTrackAPersonAtTheirOwnRate) {
  const std::vector<Walker> walkers{{{1.0, 1.0}, {1.0, 0.0}}};
  const FusionRun r = run(walkers, never, always, 3.0);
  ASSERT_EQ(r.finished.size(), 1u);
  EXPECT_GT(r.detections_on_tracks[static_cast<std::size_t>(DetectorId::kLegs2d)], 100u);
  EXPECT_EQ(r.detections_on_tracks[static_cast<std::size_t>(DetectorId::kLidar3d)], 0u);
}

}  // namespace
}  // namespace motl
