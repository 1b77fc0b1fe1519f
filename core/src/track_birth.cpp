// Track birth (tracking-and-detectors.md §1.5), track output and the end of tracks.

#include <algorithm>
#include <cmath>

#include "motl/core/tracker.hpp"

namespace motl {
namespace {

double seconds(TimeNs ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

// MultiTracker::createTracks, with three deliberate differences:
//  - each unmatched detection joins at most one sequence, the nearest in Mahalanobis distance
//    (the original appended it to every sequence in the gate, so one person could seed several);
//  - the distance is taken in the odom frame's Cartesian coordinates with R_new + R_last, each R
//    the detector's noise mapped to Cartesian at the detection (the original compared raw vectors
//    with 2R of the current detector, mixing polar and Cartesian vectors in one pool);
//  - a sequence expires by the seq_time of its own last detector, and a detection never joins a
//    sequence whose last detection has the same stamp (no zero-dt sequences: strands#112).
void Tracker::create_tracks(std::vector<Candidate>& unmatched, FrameResult& result) {
  const TimeNs now = time_ns_;
  sequences_.erase(std::remove_if(sequences_.begin(), sequences_.end(),
                                  [&](const Sequence& s) {
                                    const auto& d = options_.detectors[static_cast<std::size_t>(
                                        s.back().detection.detector)];
                                    return seconds(now - s.back().stamp_ns) > d.seq_time_s;
                                  }),
                   sequences_.end());
  const double gate2 = options_.gate * options_.gate;
  for (Candidate& u : unmatched) {
    const DetectorTrackingOptions& opts = options_.detectors[static_cast<std::size_t>(u.detection.detector)];
    std::size_t best = sequences_.size();
    double best_d2 = gate2;
    for (std::size_t k = 0; k < sequences_.size(); ++k) {
      const Candidate& last = sequences_[k].back();
      if (last.stamp_ns >= u.stamp_ns) continue;
      if (seconds(u.stamp_ns - last.stamp_ns) > opts.seq_time_s) continue;
      const Eigen::Vector2d d = u.position_odom_m - last.position_odom_m;
      const double d2 = mahalanobis_squared(d, u.cartesian_R + last.cartesian_R);
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = k;
      }
    }
    if (best == sequences_.size()) {
      if (opts.seq_size <= 1) {
        Track t;
        if (initialise({u}, t)) {
          tracks_.push_back(std::move(t));
          ++result.born;
          ++counters_.tracks_born;
        }
        continue;
      }
      sequences_.push_back({std::move(u)});
      if (sequences_.size() > std::max<std::size_t>(options_.max_candidate_sequences, 1)) {
        sequences_.erase(sequences_.begin());
        ++counters_.sequences_evicted;
      }
      continue;
    }
    Sequence& s = sequences_[best];
    s.push_back(std::move(u));
    if (s.size() < static_cast<std::size_t>(std::max(opts.seq_size, 1))) continue;
    Track t;
    if (!initialise(s, t)) {
      ++counters_.births_refused_zero_dt;
      continue;
    }
    tracks_.push_back(std::move(t));
    sequences_.erase(sequences_.begin() + static_cast<std::ptrdiff_t>(best));
    ++result.born;
    ++counters_.tracks_born;
  }
}

// flobot_tracking.h initialize(): position of the last detection, velocity from the first to
// the last, P0 from the last detection's detector. Refuses a sequence that spans no time.
bool Tracker::initialise(const Sequence& s, Track& t) {
  const Candidate& first = s.front();
  const Candidate& last = s.back();
  const double dt = seconds(last.stamp_ns - first.stamp_ns);
  if (s.size() > 1 && !(dt > 0.0)) return false;
  const Eigen::Vector2d v = s.size() > 1 ? Eigen::Vector2d((last.position_odom_m - first.position_odom_m) / dt)
                                         : Eigen::Vector2d::Zero();
  const DetectorTrackingOptions& d = options_.detectors[static_cast<std::size_t>(last.detection.detector)];
  const double p2 = d.initial_position_std_m * d.initial_position_std_m;
  const double v2 = d.initial_velocity_std_mps * d.initial_velocity_std_mps;
  t = Track{};
  t.id = next_id_++;
  t.state.x << last.position_odom_m.x(), v.x(), last.position_odom_m.y(), v.y();
  t.state.P = Eigen::Vector4d(p2, v2, p2, v2).asDiagonal();
  t.born_ns = last.stamp_ns;
  for (const Candidate& c : s) {
    const bool is_last = &c == &last;
    record(t, c, is_last ? last.position_odom_m : c.position_odom_m, v, 2.0 * p2);
  }
  return true;
}

std::vector<TrackState> Tracker::track_states() const {
  std::vector<TrackState> out;
  out.reserve(tracks_.size());
  const Eigen::Matrix2d R_t = rotation(robot_pose_.yaw_rad).transpose();
  for (const Track& t : tracks_) {
    TrackState s;
    s.id = t.id;
    s.stamp_ns = time_ns_;
    s.position_odom_m = {t.state.x(0), t.state.x(2)};
    s.velocity_odom_mps = {t.state.x(1), t.state.x(3)};
    s.position_covariance_odom << t.state.P(0, 0), t.state.P(0, 2), t.state.P(2, 0), t.state.P(2, 2);
    s.position_robot_m = to_child(robot_pose_, s.position_odom_m);
    s.velocity_robot_mps = R_t * s.velocity_odom_mps;
    s.born_ns = t.born_ns;
    s.last_update_ns = t.last_update_ns;
    s.updates = t.updates;
    s.updates_by_detector = t.updates_by_detector;
    s.last_detector = t.last_detector;
    s.last_cluster_id = t.last_cluster_id;
    out.push_back(s);
  }
  return out;
}

std::vector<FinishedTrack> Tracker::take_finished() {
  std::vector<FinishedTrack> out;
  out.swap(finished_);
  return out;
}

void Tracker::finish_all() {
  for (Track& t : tracks_) finished_.push_back({std::move(t), time_ns_, TrackEnd::kFlushed});
  tracks_.clear();
  sequences_.clear();
}

void Tracker::restart_timeline() {
  finish_all();
  odometry_.clear();
  time_ns_ = 0;
  started_ = false;
  robot_pose_ = Pose2d{};
}

}  // namespace motl
