#include "motl/core/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace motl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kMaxPredictSteps = 1000;  // beyond that every track is lost anyway

double seconds(TimeNs ns) { return static_cast<double>(ns) * 1e-9; }

Eigen::Vector2d position(const GaussianState& s) { return {s.x(0), s.x(2)}; }
Eigen::Vector2d velocity(const GaussianState& s) { return {s.x(1), s.x(3)}; }
double position_variance(const GaussianState& s) { return s.P(0, 0) + s.P(2, 2); }

// Moves a state by a rigid transform (rotation about the origin, then translation).
void transform(GaussianState& s, const Pose2d& pose) {
  StateMatrix T = StateMatrix::Zero();
  const Eigen::Matrix2d R = rotation(pose.yaw_rad);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      T(2 * r, 2 * c) = R(r, c);          // positions
      T(2 * r + 1, 2 * c + 1) = R(r, c);  // velocities
    }
  }
  s.x = T * s.x;
  s.x(0) += pose.x_m;
  s.x(2) += pose.y_m;
  s.P = T * s.P * T.transpose();
}

}  // namespace

std::array<DetectorTrackingOptions, kDetectorCount> default_detector_tracking_options() {
  std::array<DetectorTrackingOptions, kDetectorCount> d{};
  auto& lidar = d[static_cast<std::size_t>(DetectorId::kLidar3d)];
  lidar = {ObservationModelType::kPolar, 0.1, 0.1, 4, 0.3, 0.5, 1.5};
  auto& legs = d[static_cast<std::size_t>(DetectorId::kLegs2d)];
  legs = {ObservationModelType::kCartesian, 0.2, 0.2, 5, 0.2, 0.2, 1.0};
  auto& body = d[static_cast<std::size_t>(DetectorId::kUpperBodyRgbd)];
  body = {ObservationModelType::kCartesian, 0.5, 0.5, 5, 0.2, 0.2, 1.0};
  return d;
}

Tracker::Tracker(TrackerOptions options) : options_(options), odometry_(options.odometry) {}

void Tracker::add_odometry(const Odometry& o) {
  const bool first = odometry_.empty();
  if (!odometry_.add(o)) {
    ++counters_.odometry_refused;
    return;
  }
  if (first) {
    // Switching from the robot frame to the odom frame: carry live tracks over with the first
    // pose we know; candidate sequences are cheap to rebuild.
    for (Track& t : tracks_) transform(t.state, o.pose());
    sequences_.clear();
    robot_pose_ = o.pose();
  }
}

ObservationModel Tracker::model_for(DetectorId detector) const {
  const DetectorTrackingOptions& d = options_.detectors[static_cast<std::size_t>(detector)];
  ObservationModel m;
  m.type = d.model;
  m.R = Eigen::Vector2d(d.noise_x * d.noise_x, d.noise_y * d.noise_y).asDiagonal();
  m.sensor = robot_pose_;
  return m;
}

void Tracker::predict_all(TimeNs stamp_ns) {
  if (!started_) {
    started_ = true;
    time_ns_ = stamp_ns;
    return;
  }
  if (stamp_ns <= time_ns_) return;
  const double dt = seconds(stamp_ns - time_ns_);
  const double step = options_.max_predict_step_s > 0.0 ? options_.max_predict_step_s : dt;
  const auto steps = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::ceil(dt / step - 1e-9)), 1,
                                              kMaxPredictSteps);
  const double h = dt / static_cast<double>(steps);
  for (Track& t : tracks_) {
    for (std::int64_t k = 0; k < steps; ++k) {
      predict(t.state, h, options_.accel_std_x_mps2, options_.accel_std_y_mps2, options_.filter);
    }
  }
  time_ns_ = stamp_ns;
}

void Tracker::delete_lost(TimeNs stamp_ns, FrameResult* result) {
  const double limit = options_.std_limit_m * options_.std_limit_m;
  auto keep = tracks_.begin();
  for (auto it = tracks_.begin(); it != tracks_.end(); ++it) {
    if (position_variance(it->state) > limit) {
      finished_.push_back({std::move(*it), stamp_ns, TrackEnd::kLost});
      ++counters_.tracks_lost;
      if (result) ++result->deleted;
    } else {
      if (keep != it) *keep = std::move(*it);
      ++keep;
    }
  }
  tracks_.erase(keep, tracks_.end());
}

void Tracker::advance_to(TimeNs stamp_ns) {
  if (started_ && stamp_ns <= time_ns_) return;
  Pose2d pose = robot_pose_;
  if (!odometry_.empty()) {
    const OdometryLookup st = odometry_.pose_at(stamp_ns, pose);
    if (st != OdometryLookup::kOk && st != OdometryLookup::kHeld) pose = robot_pose_;
  }
  predict_all(stamp_ns);
  robot_pose_ = pose;
  delete_lost(stamp_ns, nullptr);
}

FrameResult Tracker::process(const DetectionFrame& frame) {
  FrameResult result;
  result.detections = frame.detections.size();
  if (started_ && frame.stamp_ns < time_ns_) {
    ++counters_.out_of_order_frames;
    return result;
  }
  Pose2d pose;  // identity: robot frame
  if (!odometry_.empty()) {
    const OdometryLookup st = odometry_.pose_at(frame.stamp_ns, pose);
    if (st != OdometryLookup::kOk && st != OdometryLookup::kHeld) {
      ++counters_.frames_without_pose;
      return result;
    }
  }
  result.accepted = true;
  ++counters_.frames;
  counters_.detections += frame.detections.size();
  predict_all(frame.stamp_ns);
  robot_pose_ = pose;

  // Detections into the odom frame, duplicates and garbage dropped.
  const ObservationModel model = model_for(frame.detector);
  std::vector<Candidate> candidates;
  candidates.reserve(frame.detections.size());
  for (const Detection& d : frame.detections) {
    if (!d.position_m.allFinite()) {
      ++counters_.non_finite_detections;
      continue;
    }
    Candidate c;
    c.detection = d;
    c.detection.detector = frame.detector;
    c.stamp_ns = frame.stamp_ns;
    c.position_odom_m = to_parent(pose, d.position_m);
    const bool duplicate = std::any_of(candidates.begin(), candidates.end(), [&](const Candidate& o) {
      return (o.position_odom_m - c.position_odom_m).norm() < options_.duplicate_distance_m;
    });
    if (duplicate) {
      ++counters_.duplicate_detections;
      continue;
    }
    c.model = model;
    c.z = observe_point(model, c.position_odom_m);
    c.cartesian_R = cartesian_covariance(model, c.position_odom_m);
    candidates.push_back(std::move(c));
  }

  // Gating and cost (tracking-and-detectors.md §1.4): S = H P Hᵀ + R, gate on sqrt(sᵀS⁻¹s),
  // cost sᵀS⁻¹s + ln|S|.
  const auto n_tracks = static_cast<Eigen::Index>(tracks_.size());
  const auto n_obs = static_cast<Eigen::Index>(candidates.size());
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(n_tracks, n_obs, kInf);
  std::vector<PredictedObservation> predicted(tracks_.size());
  const double gate2 = options_.gate * options_.gate;
  std::vector<char> gated(candidates.size(), 0);
  for (Eigen::Index i = 0; i < n_tracks && n_obs > 0; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    predicted[iu] = predict_observation(tracks_[iu].state, model, options_.filter);
    for (Eigen::Index j = 0; j < n_obs; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const Eigen::Vector2d s = innovation(model, candidates[ju].z, predicted[iu].z);
      const double d2 = mahalanobis_squared(s, predicted[iu].S);
      if (d2 <= gate2) {
        cost(i, j) = d2 + std::log(predicted[iu].S.determinant());
        gated[ju] = 1;
      }
    }
  }
  const Assignment assignment = options_.association == AssociationMethod::kOptimal
                                    ? optimal_assignment(cost)
                                    : greedy_assignment(cost);
  std::vector<char> used(candidates.size(), 0);
  for (std::size_t i = 0; i < assignment.size(); ++i) {
    if (assignment[i] < 0) continue;
    const auto j = static_cast<std::size_t>(assignment[i]);
    Track& t = tracks_[i];
    update(t.state, model, predicted[i], candidates[j].z);
    record(t, candidates[j], position(t.state), velocity(t.state), position_variance(t.state));
    used[j] = 1;
    ++result.associated;
  }
  counters_.associated += result.associated;

  // An unmatched detection inside some track's gate is a second detection of a tracked person
  // (a split cluster, a near-duplicate), not a new person: it does not seed a track.
  std::vector<Candidate> unmatched;
  for (std::size_t j = 0; j < candidates.size(); ++j) {
    if (used[j]) continue;
    if (gated[j]) {
      ++counters_.births_suppressed;
      continue;
    }
    unmatched.push_back(std::move(candidates[j]));
  }
  delete_lost(frame.stamp_ns, &result);
  create_tracks(unmatched, result);
  return result;
}

void Tracker::record(Track& t, const Candidate& c, const Eigen::Vector2d& position_m,
                     const Eigen::Vector2d& velocity_mps, double variance_m2) const {
  TrackObservation o;
  o.detector = c.detection.detector;
  o.stamp_ns = c.stamp_ns;
  o.position_robot_m = c.detection.position_m;
  o.position_odom_m = c.position_odom_m;
  o.filtered_position_m = position_m;
  o.filtered_velocity_mps = velocity_mps;
  o.position_variance_m2 = variance_m2;
  o.probability = c.detection.probability;
  const bool lidar = c.detection.detector == DetectorId::kLidar3d;
  o.cluster_id = lidar ? c.detection.cluster_id : 0;
  if (lidar) {
    o.features = c.detection.features;
    o.box = c.detection.box;
    o.above_gap_m = c.detection.above_gap_m;
    o.on_static_structure = c.detection.on_static_structure;
  }
  t.history.push_back(std::move(o));
  while (t.history.size() > std::max<std::size_t>(options_.max_history_entries, 1)) {
    t.history.pop_front();
    ++t.history_dropped;
  }
  t.last_update_ns = c.stamp_ns;
  t.last_detector = c.detection.detector;
  t.last_cluster_id = lidar ? c.detection.cluster_id : 0;
  ++t.updates;
  ++t.updates_by_detector[static_cast<std::size_t>(c.detection.detector)];
}

}  // namespace motl
