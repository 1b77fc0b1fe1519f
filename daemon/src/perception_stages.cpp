#include "motl/daemon/perception_stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace motl::daemon {

Detection3dStage::Detection3dStage(Detection3dStageOptions options)
    : options_(std::move(options)), detector_(options_.detection) {}

void Detection3dStage::process(const Revolution& revolution, const Model* model, Detection3dOutput& out) {
  // IROS 2018 §III-A: cluster, then classify the clusters that pass the volume filter.
  // The robot's pose at the revolution's first and last firing, for the static map.
  RevolutionPose pose;
  pose.start_ns = revolution.start_ns;
  pose.end_ns = revolution.end_ns;
  const auto known = [](OdometryLookup l) { return l == OdometryLookup::kOk || l == OdometryLookup::kHeld; };
  const bool has_pose =
      known(odometry_.pose_at(pose.start_ns, pose.start)) && known(odometry_.pose_at(pose.end_ns, pose.end));
  const std::vector<Cluster3d>& clusters = detector_.detect(revolution, has_pose ? &pose : nullptr);
  clusters_ = &clusters;
  first_cluster_id_ = next_cluster_id_;
  next_cluster_id_ += clusters.size();
  out.frame.detector = DetectorId::kLidar3d;
  out.frame.stamp_ns = revolution.end_ns;
  out.frame.detections.clear();
  out.negatives.clear();
  out.clusters = clusters.size();
  out.pose = has_pose;
  out.static_points = detector_.static_point_count();
  out.model_iteration = model != nullptr ? static_cast<std::int64_t>(model->iteration()) : -1;

  std::vector<std::size_t> negative_candidates;
  std::vector<std::size_t> structure_candidates;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const Cluster3d& c = clusters[i];
    if (!c.human_sized) {
      if (c.point_indices.size() >= options_.min_negative_points) negative_candidates.push_back(i);
      continue;
    }
    if (options_.structure_negatives_per_revolution > 0 && c.on_static_structure &&
        c.point_indices.size() >= options_.min_negative_points) {
      structure_candidates.push_back(i);
    }
    Detection d;
    d.detector = DetectorId::kLidar3d;
    d.stamp_ns = revolution.end_ns;
    d.position_m = c.centroid_m.head<2>().cast<double>();
    d.probability = model != nullptr ? model->predict_probability(c.features) : -1.0;
    d.cluster_id = first_cluster_id_ + i;
    d.features = std::make_shared<const FeatureVector>(c.features);
    d.box = c.box;
    d.above_gap_m = c.above_gap_m;
    d.on_static_structure = c.on_static_structure;
    out.frame.detections.push_back(std::move(d));
  }
  // Negatives, spread evenly over the candidates with an offset that rotates per revolution, so
  // every kind of clutter gets its turn (deterministic: no random numbers). The human-sized ones
  // on static structure first: the learner paces negatives in arrival order, and these are what
  // the classifier must tell from people at test time.
  const auto take = [&](const std::vector<std::size_t>& candidates, std::size_t limit) {
    const std::size_t n = candidates.size();
    const std::size_t want = std::min(limit, n);
    if (want == 0) return;
    const std::size_t stride = n / want;
    const std::size_t offset = static_cast<std::size_t>(revolutions_ % stride);
    for (std::size_t k = 0; k < want; ++k) {
      const std::size_t i = candidates[offset + k * stride];
      out.negatives.push_back(volume_filter_negative(clusters[i].features, revolution.end_ns, first_cluster_id_ + i));
    }
  };
  take(structure_candidates, options_.structure_negatives_per_revolution);
  take(negative_candidates, options_.negatives_per_revolution);
  ++revolutions_;
}

namespace {

// The merger waits for the detectors of the label mode.
FrameMergerOptions merge_options(const TrackingStageOptions& o) {
  FrameMergerOptions m = o.merge;
  for (std::size_t d = 0; d < kDetectorCount; ++d) {
    m.expected[d] = m.expected[d] || uses_detector(o.labels.mode, static_cast<DetectorId>(d));
  }
  return m;
}

}  // namespace

TrackingStage::TrackingStage(TrackingStageOptions options)
    : options_(std::move(options)), tracker_(options_.tracker), merger_(merge_options(options_)) {}

FrameResult TrackingStage::process(const DetectionFrame& frame, TrackingOutput& out) {
  const FrameResult result = tracker_.process(frame);
  label_finished(out);
  return result;
}

bool TrackingStage::add(DetectionFrame frame) {
  if (!uses_detector(options_.labels.mode, frame.detector)) {
    ++ignored_frames_;
    return false;
  }
  return merger_.add(std::move(frame));
}

std::size_t TrackingStage::process_ready(TrackingOutput& out) {
  std::size_t n = 0;
  while (std::optional<DetectionFrame> frame = merger_.pop()) {
    process(*frame, out);
    ++n;
  }
  return n;
}

void TrackingStage::finish(TrackingOutput& out) {
  while (std::optional<DetectionFrame> frame = merger_.pop_any()) process(*frame, out);
  tracker_.finish_all();
  label_finished(out);
}

std::size_t TrackingStage::restart_timeline(TrackingOutput& out) {
  std::size_t n = 0;
  while (std::optional<DetectionFrame> frame = merger_.pop_any()) {
    process(*frame, out);
    ++n;
  }
  tracker_.restart_timeline();
  label_finished(out);
  merger_.restart_timeline();
  return n;
}

void TrackingStage::label_finished(TrackingOutput& out) {
  for (const FinishedTrack& finished : tracker_.take_finished()) {
    TrajectoryLabels labels = label_trajectory(finished.track, options_.labels);
    out.positives.insert(out.positives.end(), labels.samples.begin(), labels.samples.end());
    out.trajectories.push_back(labels.diagnostics);
  }
}

namespace {

// Output values: finite (a filter that diverged gives 0, not an invalid document) and rounded to
// what the sensors resolve, so the datagrams stay small.
double out(double v, double resolution) { return std::isfinite(v) ? std::round(v / resolution) * resolution : 0.0; }

}  // namespace

std::string tracks_json(const Tracker& tracker, std::int64_t model_iteration) {
  nlohmann::ordered_json tracks = nlohmann::ordered_json::array();
  for (const TrackState& t : tracker.track_states()) {
    nlohmann::ordered_json seen_by = nlohmann::ordered_json::object();
    for (std::size_t d = 0; d < kDetectorCount; ++d) {
      if (t.updates_by_detector[d] > 0) seen_by[to_string(static_cast<DetectorId>(d))] = t.updates_by_detector[d];
    }
    tracks.push_back({{"id", t.id},
                      {"x", out(t.position_odom_m.x(), 1e-3)},
                      {"y", out(t.position_odom_m.y(), 1e-3)},
                      {"vx", out(t.velocity_odom_mps.x(), 1e-3)},
                      {"vy", out(t.velocity_odom_mps.y(), 1e-3)},
                      {"var_x", out(t.position_covariance_odom(0, 0), 1e-4)},
                      {"var_y", out(t.position_covariance_odom(1, 1), 1e-4)},
                      {"x_robot", out(t.position_robot_m.x(), 1e-3)},
                      {"y_robot", out(t.position_robot_m.y(), 1e-3)},
                      {"updates", t.updates},
                      {"seen_by", seen_by},
                      {"last_detector", to_string(t.last_detector)}});
  }
  const nlohmann::ordered_json doc = {{"type", "tracks"},
                              {"stamp_ns", tracker.time_ns()},
                              {"frame", tracker.uses_odometry() ? "odom" : "robot"},
                              {"model_iteration", model_iteration},
                              {"tracks", tracks}};
  return doc.dump();
}

std::string detections_json(const DetectionFrame& frame, std::int64_t model_iteration) {
  nlohmann::ordered_json detections = nlohmann::ordered_json::array();
  for (const Detection& d : frame.detections) {
    const Eigen::Vector3f size = d.box.size_m();
    detections.push_back({{"x", out(d.position_m.x(), 1e-3)},
                          {"y", out(d.position_m.y(), 1e-3)},
                          {"p", out(d.probability, 1e-4)},
                          {"cluster_id", d.cluster_id},
                          {"size", {out(size.x(), 1e-2), out(size.y(), 1e-2), out(size.z(), 1e-2)}}});
  }
  const nlohmann::ordered_json doc = {{"type", "detections"},
                              {"stamp_ns", frame.stamp_ns},
                              {"detector", to_string(frame.detector)},
                              {"model_iteration", model_iteration},
                              {"detections", detections}};
  return doc.dump();
}

}  // namespace motl::daemon
