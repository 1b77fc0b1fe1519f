#include "motl/daemon/perception_stages.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdarg>
#include <cmath>
#include <cstdio>

namespace motl::daemon {

Detection3dStage::Detection3dStage(Detection3dStageOptions options)
    : options_(std::move(options)), detector_(options_.detection) {}

void Detection3dStage::process(const Revolution& revolution, const Model* model, Detection3dOutput& out) {
  // IROS 2018 §III-A: cluster, then classify the clusters that pass the volume filter.
  const std::vector<Cluster3d>& clusters = detector_.detect(revolution);
  clusters_ = &clusters;
  first_cluster_id_ = next_cluster_id_;
  next_cluster_id_ += clusters.size();
  out.frame.detector = DetectorId::kLidar3d;
  out.frame.stamp_ns = revolution.end_ns;
  out.frame.detections.clear();
  out.negatives.clear();
  out.clusters = clusters.size();
  out.model_iteration = model != nullptr ? static_cast<std::int64_t>(model->iteration()) : -1;

  std::vector<std::size_t> negative_candidates;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const Cluster3d& c = clusters[i];
    if (!c.human_sized) {
      if (c.point_indices.size() >= options_.min_negative_points) negative_candidates.push_back(i);
      continue;
    }
    Detection d;
    d.detector = DetectorId::kLidar3d;
    d.stamp_ns = revolution.end_ns;
    d.position_m = c.centroid_m.head<2>().cast<double>();
    d.probability = model != nullptr ? model->predict_probability(c.features) : -1.0;
    d.cluster_id = first_cluster_id_ + i;
    d.features = std::make_shared<const FeatureVector>(c.features);
    d.box = c.box;
    out.frame.detections.push_back(std::move(d));
  }
  // Volume-filter negatives, spread evenly over the candidates with an offset that rotates per
  // revolution, so every kind of clutter gets its turn (deterministic: no random numbers).
  const std::size_t n = negative_candidates.size();
  const std::size_t want = std::min(options_.negatives_per_revolution, n);
  if (want > 0) {
    const std::size_t stride = n / want;
    const std::size_t offset = static_cast<std::size_t>(revolutions_ % stride);
    for (std::size_t k = 0; k < want; ++k) {
      const std::size_t i = negative_candidates[offset + k * stride];
      out.negatives.push_back(
          volume_filter_negative(clusters[i].features, revolution.end_ns, first_cluster_id_ + i));
    }
  }
  ++revolutions_;
}

TrackingStage::TrackingStage(TrackingStageOptions options) : options_(std::move(options)), tracker_(options_.tracker) {}

FrameResult TrackingStage::process(const DetectionFrame& frame, TrackingOutput& out) {
  const FrameResult result = tracker_.process(frame);
  label_finished(out);
  return result;
}

void TrackingStage::finish(TrackingOutput& out) {
  tracker_.finish_all();
  label_finished(out);
}

void TrackingStage::label_finished(TrackingOutput& out) {
  for (const FinishedTrack& finished : tracker_.take_finished()) {
    TrajectoryLabels labels = label_trajectory(finished.track, options_.labels);
    out.positives.insert(out.positives.end(), labels.samples.begin(), labels.samples.end());
    out.trajectories.push_back(labels.diagnostics);
  }
}

namespace {

void append(std::string& s, const char* format, ...) __attribute__((format(printf, 2, 3)));
void append(std::string& s, const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  if (n > 0) s.append(buffer, std::min(static_cast<std::size_t>(n), sizeof buffer - 1));
}

double finite(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

std::string tracks_json(const Tracker& tracker, std::int64_t model_iteration) {
  std::string s;
  append(s, "{\"type\":\"tracks\",\"stamp_ns\":%" PRId64 ",\"frame\":\"%s\",\"model_iteration\":%" PRId64 ",\"tracks\":[",
         tracker.time_ns(), tracker.uses_odometry() ? "odom" : "robot", model_iteration);
  bool first = true;
  for (const TrackState& t : tracker.track_states()) {
    append(s,
           "%s{\"id\":%" PRIu64 ",\"x\":%.3f,\"y\":%.3f,\"vx\":%.3f,\"vy\":%.3f,\"var_x\":%.4f,\"var_y\":%.4f,"
           "\"x_robot\":%.3f,\"y_robot\":%.3f,\"updates\":%" PRIu64 ",\"last_detector\":\"%s\"}",
           first ? "" : ",", t.id, finite(t.position_odom_m.x()), finite(t.position_odom_m.y()),
           finite(t.velocity_odom_mps.x()), finite(t.velocity_odom_mps.y()), finite(t.position_covariance_odom(0, 0)),
           finite(t.position_covariance_odom(1, 1)), finite(t.position_robot_m.x()), finite(t.position_robot_m.y()),
           t.updates, to_string(t.last_detector));
    first = false;
  }
  s += "]}";
  return s;
}

std::string detections_json(const DetectionFrame& frame, std::int64_t model_iteration) {
  std::string s;
  append(s, "{\"type\":\"detections\",\"stamp_ns\":%" PRId64 ",\"detector\":\"%s\",\"model_iteration\":%" PRId64
            ",\"detections\":[",
         frame.stamp_ns, to_string(frame.detector), model_iteration);
  bool first = true;
  for (const Detection& d : frame.detections) {
    const Eigen::Vector3f size = d.box.size_m();
    append(s, "%s{\"x\":%.3f,\"y\":%.3f,\"p\":%.4f,\"cluster_id\":%" PRIu64 ",\"size\":[%.2f,%.2f,%.2f]}",
           first ? "" : ",", finite(d.position_m.x()), finite(d.position_m.y()), finite(d.probability), d.cluster_id,
           finite(size.x()), finite(size.y()), finite(size.z()));
    first = false;
  }
  s += "]}";
  return s;
}

}  // namespace motl::daemon
