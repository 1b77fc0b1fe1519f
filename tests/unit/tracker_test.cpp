// The multi-target tracker on scripted scenarios: birth, crossing people, occlusion, the known
// crashes of bayestracking (zero dt, duplicates), observation models and filters, odometry.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "motl/core/assignment.hpp"
#include "motl/core/tracker.hpp"

namespace motl {
namespace {

constexpr TimeNs kT0 = 1767268800LL * kNsPerS;
constexpr double kInf = std::numeric_limits<double>::infinity();

TimeNs at_s(double t_s) { return kT0 + static_cast<TimeNs>(std::llround(t_s * 1e9)); }

DetectionFrame frame(double t_s, const std::vector<Eigen::Vector2d>& positions,
                     DetectorId detector = DetectorId::kLidar3d) {
  DetectionFrame f;
  f.detector = detector;
  f.stamp_ns = at_s(t_s);
  std::uint64_t next_cluster = static_cast<std::uint64_t>(std::llround(t_s * 1000.0)) * 10 + 1;
  for (const Eigen::Vector2d& p : positions) {
    Detection d;
    d.detector = detector;
    d.stamp_ns = f.stamp_ns;
    d.position_m = p;
    if (detector == DetectorId::kLidar3d) {
      d.cluster_id = next_cluster++;
      d.features = std::make_shared<const FeatureVector>();
    }
    f.detections.push_back(d);
  }
  return f;
}

TrackerOptions cartesian_options() {
  TrackerOptions o;
  auto& d = o.detectors[static_cast<std::size_t>(DetectorId::kLidar3d)];
  d.model = ObservationModelType::kCartesian;
  d.initial_position_std_m = 0.2;
  d.initial_velocity_std_mps = 1.0;
  return o;
}

const Track* find_track(const Tracker& t, std::uint64_t id) {
  for (const Track& k : t.tracks()) {
    if (k.id == id) return &k;
  }
  return nullptr;
}

TEST(AssignmentTest, OptimalBeatsGreedyOnTheClassicCase) {
  Eigen::MatrixXd c(2, 2);
  c << 1, 2, 2, 10;
  const Assignment greedy = greedy_assignment(c);
  const Assignment best = optimal_assignment(c);
  EXPECT_EQ(greedy, (Assignment{0, 1}));
  EXPECT_EQ(best, (Assignment{1, 0}));
  EXPECT_DOUBLE_EQ(assignment_cost(c, greedy), 11.0);
  EXPECT_DOUBLE_EQ(assignment_cost(c, best), 4.0);
}

TEST(AssignmentTest, GatedEntriesAreNeverAssignedAndFeasiblePairsAreMaximised) {
  Eigen::MatrixXd c(2, 2);
  c << 1, 2, 1.5, kInf;
  EXPECT_EQ(greedy_assignment(c), (Assignment{0, -1}));   // greedy strands row 1
  EXPECT_EQ(optimal_assignment(c), (Assignment{1, 0}));   // both matched
  Eigen::MatrixXd all_gated = Eigen::MatrixXd::Constant(2, 3, kInf);
  EXPECT_EQ(optimal_assignment(all_gated), (Assignment{-1, -1}));
  EXPECT_TRUE(optimal_assignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(optimal_assignment(Eigen::MatrixXd(2, 0)), (Assignment{-1, -1}));
}

// Brute force over all injective maps of the smaller side, with negative costs (ln|S|) and gates.
TEST(AssignmentTest, MatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + trial % 4;
    const int cols = 1 + (trial / 4) % 4;
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) c(i, j) = u(rng) > 3.0 ? kInf : u(rng);
    }
    // Best (most pairs, then least cost) by enumerating every row -> column-or-none map.
    int best_pairs = -1;
    double best_cost = kInf;
    std::vector<int> a(static_cast<std::size_t>(rows), -1);
    std::function<void(int, std::vector<bool>&)> go = [&](int i, std::vector<bool>& used) {
      if (i == rows) {
        int pairs = 0;
        double cost = 0.0;
        for (int r = 0; r < rows; ++r) {
          if (a[static_cast<std::size_t>(r)] >= 0) {
            ++pairs;
            cost += c(r, a[static_cast<std::size_t>(r)]);
          }
        }
        if (pairs > best_pairs || (pairs == best_pairs && cost < best_cost - 1e-9)) {
          best_pairs = pairs;
          best_cost = cost;
        }
        return;
      }
      a[static_cast<std::size_t>(i)] = -1;
      go(i + 1, used);
      for (int j = 0; j < cols; ++j) {
        if (used[static_cast<std::size_t>(j)] || !std::isfinite(c(i, j))) continue;
        used[static_cast<std::size_t>(j)] = true;
        a[static_cast<std::size_t>(i)] = j;
        go(i + 1, used);
        used[static_cast<std::size_t>(j)] = false;
      }
      a[static_cast<std::size_t>(i)] = -1;
    };
    std::vector<bool> used(static_cast<std::size_t>(cols), false);
    go(0, used);
    const Assignment got = optimal_assignment(c);
    int pairs = 0;
    for (int v : got) pairs += v >= 0 ? 1 : 0;
    ASSERT_EQ(pairs, best_pairs) << "trial " << trial;
    ASSERT_NEAR(assignment_cost(c, got), best_pairs == 0 ? 0.0 : best_cost, 1e-9) << "trial " << trial;
  }
}

TEST(TrackerTest, ATrackIsBornAfterSeqSizeDetectionsWithSequentialIds) {
  Tracker tracker(cartesian_options());  // 3D: seq_size 4, seq_time 0.3
  for (int i = 0; i < 3; ++i) {
    tracker.process(frame(0.1 * i, {{3.0 + 0.1 * i, 0.0}}));
    EXPECT_TRUE(tracker.tracks().empty());
  }
  const FrameResult r = tracker.process(frame(0.3, {{3.3, 0.0}}));
  EXPECT_EQ(r.born, 1u);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track& t = tracker.tracks()[0];
  EXPECT_EQ(t.id, 1u);
  EXPECT_EQ(t.history.size(), 4u);  // the birth sequence is the start of its history
  EXPECT_NEAR(t.state.x(1), 1.0, 1e-9);  // (last - first) / dt
  EXPECT_NEAR(t.state.P(0, 0), 0.04, 1e-12);
}

TEST(TrackerTest, SequenceWithALongerGapThanSeqTimeStartsNoTrack) {
  Tracker tracker(cartesian_options());
  for (int i = 0; i < 8; ++i) tracker.process(frame(0.4 * i, {{3.0 + 0.04 * i, 0.0}}));  // 0.4 s > 0.3 s
  EXPECT_TRUE(tracker.tracks().empty());
}

// Two people walk diagonally across each other's path; their tracks keep their ids.
TEST(TrackerTest, TwoPeopleCrossingKeepTheirIds) {
  for (const auto model : {ObservationModelType::kCartesian, ObservationModelType::kPolar}) {
    TrackerOptions o = cartesian_options();
    o.detectors[0].model = model;
    Tracker tracker(o);
    auto a = [](double t) { return Eigen::Vector2d(2.0 + 0.7 * t, -3.0 + 0.7 * t); };
    auto b = [](double t) { return Eigen::Vector2d(2.0 + 0.7 * t, 3.0 - 0.7 * t); };
    std::uint64_t id_a = 0;
    std::uint64_t id_b = 0;
    for (int i = 0; i <= 90; ++i) {
      const double t = 0.1 * i;
      tracker.process(frame(t, {a(t), b(t)}));
      if (i == 10) {
        ASSERT_EQ(tracker.tracks().size(), 2u);
        for (const Track& k : tracker.tracks()) (k.state.x(2) < 0 ? id_a : id_b) = k.id;
      }
    }
    ASSERT_EQ(tracker.tracks().size(), 2u) << to_string(model);
    EXPECT_EQ(tracker.counters().tracks_born, 2u);
    const Track* ta = find_track(tracker, id_a);
    const Track* tb = find_track(tracker, id_b);
    ASSERT_TRUE(ta && tb);
    EXPECT_LT((Eigen::Vector2d(ta->state.x(0), ta->state.x(2)) - a(9.0)).norm(), 0.2) << to_string(model);
    EXPECT_LT((Eigen::Vector2d(tb->state.x(0), tb->state.x(2)) - b(9.0)).norm(), 0.2) << to_string(model);
  }
}

// Two standing people at (5, 0) and (5, 1); then one frame sees (5, 0.45) and (5, -0.5). The
// nearest pair (track 1 with 0.45) is what greedy takes first, leaving track 2 the far one.
TEST(TrackerTest, OptimalAssociationAvoidsTheGreedyMistake) {
  auto final_y = [](AssociationMethod method) {
    TrackerOptions o = cartesian_options();
    o.gate = 100.0;  // every pair feasible: the choice is the cost's alone
    o.association = method;
    Tracker tracker(o);
    for (int i = 0; i < 6; ++i) tracker.process(frame(0.1 * i, {{5.0, 0.0}, {5.0, 1.0}}));
    EXPECT_EQ(tracker.tracks().size(), 2u);
    tracker.process(frame(0.6, {{5.0, 0.45}, {5.0, -0.5}}));
    std::vector<double> y;
    for (const Track& t : tracker.tracks()) y.push_back(t.state.x(2));
    return y;  // track order = birth order: track at 0 first
  };
  const std::vector<double> optimal = final_y(AssociationMethod::kOptimal);
  const std::vector<double> greedy = final_y(AssociationMethod::kGreedy);
  ASSERT_EQ(optimal.size(), 2u);
  ASSERT_EQ(greedy.size(), 2u);
  EXPECT_LT(optimal[0], 0.0);  // the person at 0 stepped to -0.5
  EXPECT_GT(optimal[1], 0.4);  // the person at 1 stepped to 0.45
  EXPECT_GT(greedy[0], 0.0);   // greedy: track 1 took 0.45 ...
  EXPECT_LT(greedy[1], 0.4);   // ... and dragged track 2 towards -0.5
}

TEST(TrackerTest, ATrackSurvivesAShortOcclusionAndDiesAfterALongOne) {
  Tracker tracker(cartesian_options());
  auto p = [](double t) { return Eigen::Vector2d(3.0 + 0.8 * t, 1.0); };
  double t = 0.0;
  for (; t < 3.0; t += 0.1) tracker.process(frame(t, {p(t)}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  for (; t < 3.5; t += 0.1) tracker.process(frame(t, {}));  // 0.5 s unseen
  for (; t < 5.0; t += 0.1) tracker.process(frame(t, {p(t)}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, 1u);
  const TimeNs last_seen = tracker.tracks()[0].last_update_ns;
  for (; t < 10.0; t += 0.1) tracker.process(frame(t, {}));  // 5 s unseen
  EXPECT_TRUE(tracker.tracks().empty());
  const std::vector<FinishedTrack> done = tracker.take_finished();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].reason, TrackEnd::kLost);
  EXPECT_GT(done[0].track.history.size(), 40u);
  const double lived_s = static_cast<double>(done[0].ended_ns - last_seen) * 1e-9;
  EXPECT_GT(lived_s, 1.0);  // reference §1.6: ~2.4 s for σa 1.4, 30 Hz, 3D noise
  EXPECT_LT(lived_s, 4.0);
  EXPECT_TRUE(tracker.take_finished().empty());
  // The person comes back: a new track with the next id, never a reused one.
  for (; t < 11.0; t += 0.1) tracker.process(frame(t, {p(t)}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, 2u);
}

TEST(TrackerTest, ZeroDtDuplicatesAndOutOfOrderFramesAreHandled) {
  Tracker tracker(cartesian_options());
  // The same detection twice per frame: one track, not twins.
  for (int i = 0; i < 10; ++i) tracker.process(frame(0.1 * i, {{4.0, 0.0}, {4.0, 0.0}}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.counters().duplicate_detections, 10u);
  // A second frame at the same stamp (dt = 0): accepted, no prediction, nothing breaks.
  const FrameResult same = tracker.process(frame(0.9, {{4.0, 0.0}}));
  EXPECT_TRUE(same.accepted);
  EXPECT_EQ(same.associated, 1u);
  EXPECT_TRUE(tracker.tracks()[0].state.x.allFinite());
  // A frame from the past: dropped and counted, the tracks untouched.
  const StateVector before = tracker.tracks()[0].state.x;
  const FrameResult old = tracker.process(frame(0.5, {{9.0, 9.0}}));
  EXPECT_FALSE(old.accepted);
  EXPECT_EQ(tracker.counters().out_of_order_frames, 1u);
  EXPECT_EQ(tracker.tracks()[0].state.x, before);
  // Non-finite positions are dropped.
  tracker.process(frame(1.0, {{std::numeric_limits<double>::quiet_NaN(), 0.0}, {4.0, 0.0}}));
  EXPECT_EQ(tracker.counters().non_finite_detections, 1u);
  EXPECT_TRUE(tracker.tracks()[0].state.x.allFinite());
}

TEST(TrackerTest, DetectionsThatSpanNoTimeNeverStartATrack) {
  Tracker tracker(cartesian_options());
  for (int i = 0; i < 6; ++i) tracker.process(frame(1.0, {{4.0 + 0.05 * i, 0.0}}));  // all at one stamp
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_EQ(tracker.counters().tracks_born, 0u);
}

// Noisy detections of a walker at 1 m/s, 10 Hz, in either model; both filters converge.
GaussianState run_walker(ObservationModelType model, FilterType filter) {
  TrackerOptions o = cartesian_options();
  o.filter = filter;
  o.detectors[0].model = model;
  o.detectors[0].noise_x = model == ObservationModelType::kPolar ? 0.02 : 0.1;  // rad or m
  o.detectors[0].noise_y = 0.1;
  Tracker tracker(o);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    const Eigen::Vector2d truth(2.0 + 0.6 * t, 4.0 - 0.8 * t);
    Eigen::Vector2d z = truth;
    if (model == ObservationModelType::kPolar) {
      const double bearing = std::atan2(truth.y(), truth.x()) + 0.02 * n(rng);
      const double range = truth.norm() + 0.1 * n(rng);
      z = range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    } else {
      z += 0.1 * Eigen::Vector2d(n(rng), n(rng));
    }
    tracker.process(frame(t, {z}));
  }
  EXPECT_EQ(tracker.tracks().size(), 1u);
  return tracker.tracks().empty() ? GaussianState{} : tracker.tracks()[0].state;
}

TEST(TrackerTest, PolarAndCartesianUpdatesConvergeAndUkfAgreesWithEkf) {
  const Eigen::Vector2d truth_p(8.0, -4.0);
  const Eigen::Vector2d truth_v(0.6, -0.8);
  for (const auto model : {ObservationModelType::kCartesian, ObservationModelType::kPolar}) {
    const GaussianState ukf = run_walker(model, FilterType::kUkf);
    const GaussianState ekf = run_walker(model, FilterType::kEkf);
    for (const GaussianState* s : {&ukf, &ekf}) {
      EXPECT_LT((Eigen::Vector2d(s->x(0), s->x(2)) - truth_p).norm(), 0.25) << to_string(model);
      EXPECT_LT((Eigen::Vector2d(s->x(1), s->x(3)) - truth_v).norm(), 0.3) << to_string(model);
    }
    EXPECT_LT((ukf.x - ekf.x).norm(), 0.05) << to_string(model);
    EXPECT_LT((ukf.P - ekf.P).norm(), 0.01) << to_string(model);
  }
}

TEST(TrackFilterTest, UkfAndEkfAreIdenticalForLinearModels) {
  GaussianState a;
  a.x << 1.0, 0.5, 2.0, -0.3;
  a.P = Eigen::Vector4d(0.04, 1.0, 0.04, 1.0).asDiagonal();
  GaussianState b = a;
  predict(a, 0.1, 1.4, 1.4, FilterType::kUkf);
  predict(b, 0.1, 1.4, 1.4, FilterType::kEkf);
  EXPECT_LT((a.x - b.x).norm(), 1e-12);
  EXPECT_LT((a.P - b.P).norm(), 1e-12);
  // Q = G diag(q) G^T per axis: σ² [[dt⁴/4, dt³/2], [dt³/2, dt²]].
  const StateMatrix Q = cv_process_noise(0.1, 1.4, 1.4);
  EXPECT_NEAR(Q(0, 0), 1.96 * 1e-4 / 4, 1e-15);
  EXPECT_NEAR(Q(0, 1), 1.96 * 1e-3 / 2, 1e-15);
  EXPECT_NEAR(Q(1, 1), 1.96 * 1e-2, 1e-15);
}

// A person stands at (6, 1) in the odom frame while the robot drives forward and turns.
TEST(TrackerTest, AStaticPersonStaysStaticInOdomWhileTheRobotDrives) {
  const Eigen::Vector2d person(6.0, 1.0);
  auto robot = [](double t) { return Pose2d{0.5 * t, 0.1 * t, 0.15 * t}; };
  Tracker with_odometry(cartesian_options());
  Tracker without(cartesian_options());
  for (int i = 0; i <= 60; ++i) {
    const double t = 0.1 * i;
    for (int k = 0; k < 5; ++k) {  // 50 Hz odometry
      const double to = t + 0.02 * k;
      const Pose2d p = robot(to);
      with_odometry.add_odometry(Odometry{at_s(to), p.x_m, p.y_m, p.yaw_rad});
    }
    const DetectionFrame f = frame(t, {to_child(robot(t), person)});
    EXPECT_TRUE(with_odometry.process(f).accepted);
    without.process(f);
  }
  ASSERT_TRUE(with_odometry.uses_odometry());
  ASSERT_EQ(with_odometry.tracks().size(), 1u);
  const std::vector<TrackState> s = with_odometry.track_states();
  EXPECT_LT((s[0].position_odom_m - person).norm(), 0.05);
  EXPECT_LT(s[0].velocity_odom_mps.norm(), 0.1);
  // The robot-frame view is the same person seen from the robot's pose now.
  EXPECT_LT((s[0].position_robot_m - to_child(robot(6.0), person)).norm(), 0.05);
  // Without compensation the robot's motion becomes the person's.
  ASSERT_EQ(without.tracks().size(), 1u);
  EXPECT_GT(without.track_states()[0].velocity_odom_mps.norm(), 0.4);
}

TEST(TrackerTest, FramesWithoutAnOdometryPoseAreDroppedOnceOdometryIsInUse) {
  Tracker tracker(cartesian_options());
  tracker.add_odometry(Odometry{at_s(1.0), 0.0, 0.0, 0.0});
  EXPECT_FALSE(tracker.process(frame(0.5, {{3.0, 0.0}})).accepted);  // before the first pose
  EXPECT_TRUE(tracker.process(frame(1.1, {{3.0, 0.0}})).accepted);   // held for 0.2 s
  EXPECT_FALSE(tracker.process(frame(2.0, {{3.0, 0.0}})).accepted);  // odometry went silent
  EXPECT_EQ(tracker.counters().frames_without_pose, 2u);
}

TEST(TrackerTest, HistoryIsBoundedAndFinishAllHandsOverEveryTrack) {
  TrackerOptions o = cartesian_options();
  o.max_history_entries = 10;
  Tracker tracker(o);
  for (int i = 0; i < 30; ++i) tracker.process(frame(0.1 * i, {{3.0 + 0.05 * i, 0.0}}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].history.size(), 10u);
  EXPECT_EQ(tracker.tracks()[0].history_dropped, 20u);
  EXPECT_EQ(tracker.tracks()[0].history.back().stamp_ns, at_s(2.9));
  EXPECT_TRUE(tracker.tracks()[0].history.back().features != nullptr);
  tracker.finish_all();
  EXPECT_TRUE(tracker.tracks().empty());
  const std::vector<FinishedTrack> done = tracker.take_finished();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].reason, TrackEnd::kFlushed);
}

// A recording replayed again at 10x: the new pass's frames and odometry come 18 s before the
// old pass's. restart_timeline() ends the live tracks and takes the new timeline from scratch.
TEST(TrackerTest, ARestartedTimelineEndsTheTracksAndTakesTheEarlierFramesAndOdometry) {
  Tracker tracker(cartesian_options());
  auto drive = [&](double from_s) {
    for (int i = 0; i < 20; ++i) {
      const double t = from_s + 0.1 * i;
      for (int k = 0; k < 5; ++k) tracker.add_odometry(Odometry{at_s(t + 0.02 * k), 0.0, 0.0, 0.0});
      EXPECT_TRUE(tracker.process(frame(t, {{3.0 + 0.1 * i, 0.0}})).accepted) << t;
    }
  };
  drive(20.0);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const std::uint64_t first_id = tracker.tracks()[0].id;
  // Without a restart the earlier pass is out of order, frame by frame.
  EXPECT_FALSE(tracker.process(frame(2.0, {{3.0, 0.0}})).accepted);
  EXPECT_EQ(tracker.counters().out_of_order_frames, 1u);
  tracker.restart_timeline();
  const std::vector<FinishedTrack> ended = tracker.take_finished();
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].reason, TrackEnd::kFlushed);
  EXPECT_EQ(ended[0].track.id, first_id);
  EXPECT_FALSE(tracker.uses_odometry());  // the old pass's poses are gone
  drive(2.0);  // every frame accepted, with a pose from the new pass's odometry
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_GT(tracker.tracks()[0].id, first_id);  // ids go on
  EXPECT_EQ(tracker.counters().out_of_order_frames, 1u);
  EXPECT_EQ(tracker.counters().frames_without_pose, 0u);
}

}  // namespace
}  // namespace motl
