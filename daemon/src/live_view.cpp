#include "motl/daemon/live_view.hpp"

#include <cmath>
#include <utility>

#include <nlohmann/json.hpp>

namespace motl::daemon {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Centimetres: the page draws at a few pixels a metre, and integers keep the frames small.
long cm(double metres) { return std::lround(metres * 100.0); }
double rounded(double value, double scale) { return std::round(value * scale) / scale; }

nlohmann::json probability_json(double p) {
  return std::isfinite(p) && p >= 0.0 ? nlohmann::json(rounded(p, 1000.0)) : nlohmann::json(nullptr);
}

}  // namespace

std::vector<ViewPoint> decimate_points(const std::vector<LidarPoint>& points, std::size_t max_points,
                                       const Eigen::Isometry3f& sensor_to_robot) {
  std::vector<ViewPoint> out;
  if (points.empty() || max_points == 0) return out;
  const std::size_t stride = (points.size() + max_points - 1) / max_points;
  out.reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride) {
    const LidarPoint& p = points[i];
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) continue;
    const Eigen::Vector3f r = sensor_to_robot * Eigen::Vector3f(p.x_m, p.y_m, p.z_m);
    out.push_back({r.x(), r.y(), r.z()});
  }
  return out;
}

std::vector<ViewSensor> view_sensors(const PerceptionOptions& options, bool hokuyo, bool xtion) {
  std::vector<ViewSensor> sensors;
  sensors.push_back({"vlp16", 0.0f, 0.0f, 0.0f, static_cast<float>(2.0 * kPi), 100.0f});
  if (hokuyo) {
    const LaserMount& m = options.hokuyo_mount;
    sensors.push_back({"hokuyo", static_cast<float>(m.x_m), static_cast<float>(m.y_m), static_cast<float>(m.yaw_rad),
                       static_cast<float>(270.0 * kPi / 180.0), 30.0f});
  }
  if (xtion) {
    const CameraMount& m = options.xtion_mount;
    sensors.push_back({"xtion", static_cast<float>(m.x_m), static_cast<float>(m.y_m), static_cast<float>(m.yaw_rad),
                       static_cast<float>(58.0 * kPi / 180.0), 3.5f});
  }
  return sensors;
}

ViewFrameBuilder::ViewFrameBuilder(std::vector<ViewSensor> sensors, ViewFrameBuilderOptions options)
    : options_(options), sensors_(std::move(sensors)) {}

void ViewFrameBuilder::add_detections(const DetectionFrame& frame) {
  const auto i = static_cast<std::size_t>(frame.detector);
  if (i < latest_.size()) latest_[i] = frame;
}

void ViewFrameBuilder::clear_detections() {
  for (DetectionFrame& f : latest_) f = DetectionFrame{};
  points_.clear();
}

void ViewFrameBuilder::add_trajectories(const std::vector<TrajectoryDiagnostics>& trajectories) {
  for (const TrajectoryDiagnostics& t : trajectories) {
    trajectories_.push_back({t.track_id, t.decision, t.reason, t.probability, t.samples});
    while (trajectories_.size() > options_.trajectories_kept) trajectories_.pop_front();
  }
}

ViewFrame ViewFrameBuilder::build(const Tracker& tracker, std::int64_t model_iteration) {
  ViewFrame f;
  f.seq = ++seq_;
  f.stamp_ns = tracker.time_ns();
  f.model_iteration = model_iteration;
  f.robot = tracker.robot_pose();
  f.odometry = tracker.uses_odometry();
  const double c = std::cos(f.robot.yaw_rad), s = std::sin(f.robot.yaw_rad);
  const auto to_odom_x = [&](double x, double y) { return static_cast<float>(f.robot.x_m + c * x - s * y); };
  const auto to_odom_y = [&](double x, double y) { return static_cast<float>(f.robot.y_m + s * x + c * y); };
  f.points.reserve(points_.size());
  for (const ViewPoint& p : points_) f.points.push_back({to_odom_x(p.x_m, p.y_m), to_odom_y(p.x_m, p.y_m), p.z_m});
  for (const Detection& d : latest_[static_cast<std::size_t>(DetectorId::kLidar3d)].detections) {
    const Eigen::Vector3f size = d.box.size_m();
    f.clusters.push_back({d.cluster_id, to_odom_x(d.position_m.x(), d.position_m.y()),
                          to_odom_y(d.position_m.x(), d.position_m.y()), size.x(), size.y(), size.z(), d.probability});
  }
  for (std::size_t i = 1; i < latest_.size(); ++i) {
    for (const Detection& d : latest_[i].detections)
      f.detections.push_back({d.detector, to_odom_x(d.position_m.x(), d.position_m.y()),
                              to_odom_y(d.position_m.x(), d.position_m.y()), d.probability});
  }
  for (const Track& t : tracker.tracks()) {
    ViewTrack v;
    v.id = t.id;
    v.x_m = static_cast<float>(t.state.x(0));  // [x, vx, y, vy]
    v.vx_mps = static_cast<float>(t.state.x(1));
    v.y_m = static_cast<float>(t.state.x(2));
    v.vy_mps = static_cast<float>(t.state.x(3));
    v.seen_by = t.updates_by_detector;
    const std::size_t n = std::min(t.history.size(), options_.trail_points);
    v.trail.reserve(2 * n);
    for (auto it = t.history.end() - static_cast<std::ptrdiff_t>(n); it != t.history.end(); ++it) {
      v.trail.push_back(static_cast<float>(it->filtered_position_m.x()));
      v.trail.push_back(static_cast<float>(it->filtered_position_m.y()));
    }
    f.tracks.push_back(std::move(v));
  }
  f.trajectories.assign(trajectories_.begin(), trajectories_.end());
  f.sensors = sensors_;
  return f;
}

std::string view_frame_json(const ViewFrame& f) {
  using nlohmann::json;
  json points = json::array();
  for (const ViewPoint& p : f.points) {
    points.push_back(cm(p.x_m));
    points.push_back(cm(p.y_m));
    points.push_back(cm(p.z_m));
  }
  json clusters = json::array();
  for (const ViewCluster& c : f.clusters)
    clusters.push_back({{"id", c.id}, {"x", rounded(c.x_m, 100.0)}, {"y", rounded(c.y_m, 100.0)},
                        {"w", rounded(c.width_m, 100.0)}, {"d", rounded(c.depth_m, 100.0)},
                        {"h", rounded(c.height_m, 100.0)}, {"p", probability_json(c.probability)}});
  json detections = json::array();
  for (const ViewDetection& d : f.detections)
    detections.push_back({{"detector", to_string(d.detector)}, {"x", rounded(d.x_m, 100.0)},
                          {"y", rounded(d.y_m, 100.0)}, {"p", probability_json(d.probability)}});
  json tracks = json::array();
  for (const ViewTrack& t : f.tracks) {
    json trail = json::array();
    for (float v : t.trail) trail.push_back(cm(v));
    json seen = json::object();
    for (std::size_t i = 0; i < kDetectorCount; ++i) seen[to_string(static_cast<DetectorId>(i))] = t.seen_by[i];
    tracks.push_back({{"id", t.id}, {"x", rounded(t.x_m, 100.0)}, {"y", rounded(t.y_m, 100.0)},
                      {"vx", rounded(t.vx_mps, 100.0)}, {"vy", rounded(t.vy_mps, 100.0)}, {"seen_by", seen},
                      {"trail", trail}});
  }
  json trajectories = json::array();
  for (const ViewTrajectory& t : f.trajectories)
    trajectories.push_back({{"track_id", t.track_id}, {"decision", to_string(t.decision)},
                            {"reason", to_string(t.reason)}, {"probability", probability_json(t.probability)},
                            {"samples", t.samples}});
  json sensors = json::array();
  for (const ViewSensor& s : f.sensors)
    sensors.push_back({{"name", s.name}, {"x", rounded(s.x_m, 1000.0)}, {"y", rounded(s.y_m, 1000.0)},
                       {"yaw", rounded(s.yaw_rad, 1000.0)}, {"fov", rounded(s.fov_rad, 1000.0)},
                       {"range", rounded(s.range_m, 100.0)}});
  json doc = {{"type", "view"},
              {"seq", f.seq},
              {"stamp_ns", f.stamp_ns},
              {"model_iteration", f.model_iteration},
              {"odometry", f.odometry},
              {"robot", {{"x", rounded(f.robot.x_m, 1000.0)}, {"y", rounded(f.robot.y_m, 1000.0)},
                         {"yaw", rounded(f.robot.yaw_rad, 1000.0)}}},
              {"points_cm", std::move(points)},
              {"clusters", std::move(clusters)},
              {"detections", std::move(detections)},
              {"tracks", std::move(tracks)},
              {"trajectories", std::move(trajectories)},
              {"sensors", std::move(sensors)}};
  if (f.has_truth) {
    json truth = json::array();
    for (const ViewTruth& t : f.truth)
      truth.push_back({{"id", t.id}, {"x", rounded(t.x_m, 100.0)}, {"y", rounded(t.y_m, 100.0)}});
    doc["truth"] = std::move(truth);
  }
  return doc.dump(-1, ' ', false, json::error_handler_t::replace);
}

StatusServer::Endpoint view_page_endpoint() {
  return {"text/html; charset=utf-8", [] { return std::string(embedded::view_page_html()); }};
}

void LiveFeed::connect(Listener listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  listener_ = std::move(listener);
}

void LiveFeed::disconnect() {
  std::lock_guard<std::mutex> lock(mutex_);
  listener_ = nullptr;
  viewers_.store(0, std::memory_order_relaxed);
}

void LiveFeed::publish(ViewFrame frame) {
  auto shared = std::make_shared<const ViewFrame>(std::move(frame));
  std::lock_guard<std::mutex> lock(mutex_);
  if (!listener_) return;
  listener_(std::move(shared));
  published_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace motl::daemon
