#pragma once
// The live view's frames (README "Live view"): what the browser page draws for one revolution,
// in the odometry frame: the VLP-16's points (decimated), the human-sized 3D clusters with their
// classifier probability, each detector's newest detections, the tracks with their trails, the
// last trajectories' label decisions, the sensors' fields of view and, offline, the ground truth.
//
// A frame is plain data. The pipeline's tracker thread fills one only while someone watches
// (LiveFeed::wanted) and hands it over; turning it into JSON (view_frame_json) happens on the
// status server's thread, once per frame whatever the number of viewers. `motl view` builds
// the same frames from an offline run, so both pages draw the same thing.
//
// Thread-safety: ViewFrameBuilder is thread-compatible (one tracker thread); LiveFeed is
// thread-safe; view_frame_json is a pure function.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "motl/core/detection.hpp"
#include "motl/core/label_generator.hpp"
#include "motl/core/lidar_point.hpp"
#include "motl/core/odometry.hpp"
#include "motl/core/tracker.hpp"
#include "motl/daemon/perception_config.hpp"
#include "motl/daemon/status_server.hpp"

namespace motl::daemon {

struct ViewPoint {
  float x_m = 0.0f, y_m = 0.0f, z_m = 0.0f;
};

struct ViewCluster {  // a human-sized 3D cluster (a 3D detection)
  std::uint64_t id = 0;
  float x_m = 0.0f, y_m = 0.0f;  // centre, odom frame
  float width_m = 0.0f, depth_m = 0.0f, height_m = 0.0f;
  double probability = -1.0;  // the classifier's; -1 before the first model
};

struct ViewDetection {  // a leg pair or an upper body (3D detections are the clusters)
  DetectorId detector = DetectorId::kLegs2d;
  float x_m = 0.0f, y_m = 0.0f;  // odom frame
  double probability = -1.0;
};

struct ViewTrack {
  std::uint64_t id = 0;
  float x_m = 0.0f, y_m = 0.0f, vx_mps = 0.0f, vy_mps = 0.0f;
  std::array<std::uint64_t, kDetectorCount> seen_by{};  // updates per detector
  std::vector<float> trail;  // x, y pairs, oldest first (filtered positions)
};

struct ViewTrajectory {  // a finished trajectory and what the label generator decided
  std::uint64_t track_id = 0;
  TrajectoryDecision decision = TrajectoryDecision::kRejected;
  DecisionReason reason = DecisionReason::kNotHumanMotion;
  double probability = 0.0;  // NaN when no detection carried one
  std::size_t samples = 0;
};

struct ViewSensor {
  std::string name;  // "vlp16", "hokuyo", "xtion"
  float x_m = 0.0f, y_m = 0.0f, yaw_rad = 0.0f;  // robot frame
  float fov_rad = 0.0f, range_m = 0.0f;
};

struct ViewTruth {  // offline: a person's centre in the truth (odom frame)
  std::uint32_t id = 0;
  float x_m = 0.0f, y_m = 0.0f;
};

struct ViewFrame {
  std::uint64_t seq = 0;  // frames built so far, from 1
  TimeNs stamp_ns = 0;
  std::int64_t model_iteration = -1;
  Pose2d robot;           // in the odom frame (identity without odometry)
  bool odometry = false;  // the tracker works in the odom frame
  std::vector<ViewPoint> points;
  std::vector<ViewCluster> clusters;
  std::vector<ViewDetection> detections;
  std::vector<ViewTrack> tracks;
  std::vector<ViewTrajectory> trajectories;  // newest last
  std::vector<ViewSensor> sensors;
  bool has_truth = false;
  std::vector<ViewTruth> truth;
};

// Evenly spaced points by index (so every ring keeps points), at most `max_points`, moved from
// the sensor frame into the robot frame (z above the floor) with the sensor's mounting pose.
std::vector<ViewPoint> decimate_points(const std::vector<LidarPoint>& points, std::size_t max_points,
                                       const Eigen::Isometry3f& sensor_to_robot);

// The sensors MOTL reads, at their mounts, with their nominal fields of view
// (../reference sensors.md): VLP-16 360 degrees, Hokuyo 270 degrees to 30 m, Xtion 58 degrees.
std::vector<ViewSensor> view_sensors(const PerceptionOptions& options, bool hokuyo, bool xtion);

struct ViewFrameBuilderOptions {
  std::size_t trail_points = 50;      // per track
  std::size_t trajectories_kept = 8;  // newest decisions shown
};

class ViewFrameBuilder {
 public:
  explicit ViewFrameBuilder(std::vector<ViewSensor> sensors, ViewFrameBuilderOptions options = {});
  // The newest revolution's points (robot frame, from decimate_points).
  void set_points(std::vector<ViewPoint> points) { points_ = std::move(points); }
  // A detection frame as it enters the tracker: the newest of each detector is drawn.
  void add_detections(const DetectionFrame& frame);
  void add_trajectories(const std::vector<TrajectoryDiagnostics>& trajectories);
  // Forgets the detections and points kept so far (the view had no viewer for a while).
  void clear_detections();
  // The frame at the tracker's time: points and detections moved into the odom frame with the
  // tracker's robot pose.
  ViewFrame build(const Tracker& tracker, std::int64_t model_iteration);

 private:
  ViewFrameBuilderOptions options_;
  std::vector<ViewSensor> sensors_;
  std::vector<ViewPoint> points_;
  std::array<DetectionFrame, kDetectorCount> latest_;
  std::deque<ViewTrajectory> trajectories_;
  std::uint64_t seq_ = 0;
};

// One line of JSON (no newline inside; README "Live view" documents the fields).
std::string view_frame_json(const ViewFrame& frame);

// GET / of the status server: the page (daemon/web/view.html, compiled in).
StatusServer::Endpoint view_page_endpoint();

// The hand-over from the pipeline to the status server. The server connects a listener and
// says how many viewers it has; the pipeline asks wanted() before building a frame and
// publishes it. publish() never waits for a viewer: the listener only queues the frame.
class LiveFeed {
 public:
  using Listener = std::function<void(std::shared_ptr<const ViewFrame>)>;
  void connect(Listener listener);
  void disconnect();
  void set_viewers(std::size_t viewers) { viewers_.store(viewers, std::memory_order_relaxed); }
  std::size_t viewers() const { return viewers_.load(std::memory_order_relaxed); }
  bool wanted() const { return viewers() > 0; }
  void publish(ViewFrame frame);
  std::uint64_t published() const { return published_.load(std::memory_order_relaxed); }

 private:
  std::mutex mutex_;
  Listener listener_;
  std::atomic<std::size_t> viewers_{0};
  std::atomic<std::uint64_t> published_{0};
};

}  // namespace motl::daemon

namespace motl::embedded {
// daemon/web/view.html, compiled in (cmake/embed.cmake).
std::string_view view_page_html();
}  // namespace motl::embedded
