#pragma once
// motld's learning loop (ARCHITECTURE.md "Data flow and threads"), after the VLP-16 assembler:
//
//   [assembly thread]   on_revolution() -> revolution queue (SPSC; full: counted drop)
//   [3D detection]      model snapshot once per revolution -> Detection3dStage -> bundle queue
//   [hokuyo rx]         hokuyo::Client: SCIP scans -> scan queue            (hokuyo.enabled)
//   [leg detection]     LegDetector -> leg frame queue
//   [OpenNI2 frames]    xtion::Client: depth frames -> its frame pool queue  (xtion.enabled)
//   [upper-body det.]   UpperBodyDetector -> upper-body frame queue
//   [odometry rx]       UDP odometry datagrams -> odometry queue            (when a port is set)
//   [tracker + labels]  odometry, then the 3D and leg frames merged in stamp order ->
//                       TrackingStage -> samples -> learner queue;
//                       tracks and detections as JSON datagrams             (when configured)
//   [learner]           LearnerThread: background retraining, model slot, state directory
//
// Every queue is a bounded SpscQueue with exactly one producer and one consumer thread; nothing
// on the sensor path waits for training: the detection thread reads the model slot, the
// learner writes it.
//
// Thread-safety: construct, start(), stop() from the main thread; on_revolution() from the one
// assembly thread; snapshot() and the heartbeats from any thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "motl/core/clock_sync.hpp"
#include "motl/core/model_slot.hpp"
#include "motl/core/odometry.hpp"
#include "motl/daemon/config.hpp"
#include "motl/daemon/health.hpp"
#include "motl/daemon/json_sender.hpp"
#include "motl/daemon/latency_recorder.hpp"
#include "motl/daemon/learner_thread.hpp"
#include "motl/daemon/live_view.hpp"
#include "motl/daemon/perception_config.hpp"
#include "motl/core/frame_merger.hpp"
#include "motl/core/laser_scan.hpp"
#include "motl/core/leg_classifier.hpp"
#include "motl/drivers/doorbell.hpp"
#include "motl/drivers/hokuyo_client.hpp"
#include "motl/drivers/spsc_queue.hpp"
#include "motl/drivers/udp_source.hpp"
#include "motl/drivers/xtion_client.hpp"

namespace motl::daemon {

struct PerceptionSnapshot {
  // 3D detection thread.
  std::uint64_t revolutions_received = 0;
  std::uint64_t revolutions_dropped = 0;   // revolution queue full
  std::uint64_t revolutions_processed = 0;
  std::uint64_t clusters = 0;
  std::uint64_t detections = 0;            // human-sized clusters sent to the tracker
  std::uint64_t negatives = 0;             // volume-filter negatives sent to the learner
  std::uint64_t revolutions_with_pose = 0; // the static map had the robot's pose (odometry)
  std::uint64_t static_points = 0;         // points on the static map's structure, all revolutions
  std::uint64_t frames_dropped = 0;        // frame queue full
  LatencySummary detection_latency;        // per revolution: filter, cluster, features, classify
  LatencySummary revolution_age;           // revolution end -> detections ready (host clock)
  std::size_t revolution_queue_depth = 0, revolution_queue_capacity = 0;
  std::size_t frame_queue_depth = 0, frame_queue_capacity = 0;
  // Tracker + label generator thread.
  std::uint64_t frames_tracked = 0;
  TrackerCounters tracker;
  std::size_t live_tracks = 0;
  std::uint64_t trajectories = 0;
  std::uint64_t human_trajectories = 0;
  std::uint64_t positives = 0;
  std::uint64_t samples_dropped = 0;       // learner queue full
  std::uint64_t timeline_restarts = 0;     // the 3D frames started again further back (TimelineRestart)
  LatencySummary tracking_latency;
  // Hokuyo and leg detection.
  bool hokuyo_enabled = false;
  bool legs_enabled = false;               // leg detection runs (hokuyo on and a leg model loaded)
  std::optional<hokuyo::ClientStats> hokuyo;
  std::uint64_t leg_scans = 0;             // scans through the leg detector
  std::uint64_t leg_detections = 0;        // people found in them
  std::uint64_t leg_frames_dropped = 0;    // leg frame queue full
  LatencySummary leg_latency;              // per scan: segment, features, classify, pair
  std::size_t scan_queue_depth = 0, scan_queue_capacity = 0;
  std::size_t leg_frame_queue_depth = 0, leg_frame_queue_capacity = 0;
  // Xtion and upper-body detection.
  bool xtion_enabled = false;
  bool upper_body_enabled = false;         // upper-body detection runs (xtion on and a template loaded)
  std::optional<xtion::ClientStats> xtion;
  std::uint64_t depth_frames = 0;          // depth frames through the upper-body detector
  std::uint64_t upper_body_detections = 0;  // people found in them
  std::uint64_t upper_body_frames_dropped = 0;  // upper-body frame queue full
  LatencySummary upper_body_latency;       // per depth frame: ROIs, templates, NMS
  std::size_t upper_body_queue_depth = 0, upper_body_queue_capacity = 0;
  FrameMergerCounters merge;               // tracker thread: frames merged in stamp order
  std::uint64_t frames_ignored = 0;        // frames of detectors outside the label mode
  // Odometry.
  bool odometry_enabled = false;
  std::uint16_t odometry_port = 0;
  std::uint64_t odometry_received = 0;
  std::uint64_t odometry_refused = 0;      // malformed datagrams
  std::uint64_t odometry_truncated = 0;    // larger than any datagram MOTL accepts (MSG_TRUNC)
  std::uint64_t odometry_stamp_future = 0;  // stamped too far after their receive time
  std::uint64_t odometry_stamp_past = 0;    // too far before it
  std::uint64_t odometry_implausible = 0;   // absurd position or velocity (or non-finite)
  std::uint64_t odometry_filtered = 0;      // from a sender other than odometry.sender
  std::uint64_t odometry_dropped = 0;      // odometry queue full
  // Output and learner.
  JsonSenderCounters output;
  bool output_enabled = false;
  LearnerStats learner;
  std::int64_t model_iteration = -1;       // of the model in the slot, -1 = none
};

class PerceptionPipeline {
 public:
  PerceptionPipeline(const DaemonConfig& config, std::filesystem::path state_dir);
  ~PerceptionPipeline();
  PerceptionPipeline(const PerceptionPipeline&) = delete;
  PerceptionPipeline& operator=(const PerceptionPipeline&) = delete;

  // A reload's live keys (README "Reload"): the label generator's thresholds (not the mode), the
  // learner's quotas, halting and SVM parameters, and the output target. Main thread, after
  // start(); each thread takes its part at its next iteration.
  void reconfigure(const DaemonConfig& config);

  // The live view's feed (README "Live view"): while it has viewers, the tracker thread builds
  // a ViewFrame per 3D frame and publishes it. Call before start(); the feed outlives stop().
  void set_live_feed(LiveFeed* feed, std::size_t view_points);

  // Loads the learner's state and model, binds the odometry socket, starts the threads. Throws
  // std::runtime_error when a socket cannot be set up.
  void start();
  // Stops in reverse order: detection drains its queue, the tracker flushes its tracks into
  // labels, the learner saves. Idempotent.
  void stop();

  // The assembly thread's revolution sink. Never blocks.
  void on_revolution(Revolution&& revolution);
  // The assembly thread's per-packet hook (Vlp16PipelineOptions::on_data_packet): the VLP-16's
  // stamps set the data timeline a Hokuyo or an Xtion joins when it connects. Never blocks long.
  void on_data_packet(TimeNs stamp_ns, TimeNs host_ns);

  PerceptionSnapshot snapshot() const;
  // The 3D detection and tracker threads', and the odometry, legs and upper-body threads' when
  // they run. From the thread that calls start() and stop() (it reads which threads exist).
  std::vector<ThreadHeartbeat> heartbeats() const;
  std::uint16_t odometry_port() const { return odometry_port_; }

 private:
  struct Bundle {
    Detection3dOutput detection;
    std::vector<ViewPoint> view_points;  // decimated, only while the live view has viewers
  };
  void detection_loop();
  void legs_loop();
  void upper_body_loop();
  void odometry_loop();
  // The same for a sensor other than the VLP-16, while the VLP-16 has delivered nothing.
  void advance_data_clock_without_reference(TimeNs stamp_ns);
  // Raises data_clock_ns_ to `stamp_ns` (any thread).
  void advance_data_clock(TimeNs stamp_ns);
  // How far the data timeline runs ahead of the host now (0 live; > 0 in a fast replay).
  TimeNs timeline_lead() const;
  void tracker_loop();

  PerceptionOptions options_;
  OdometryConfig odometry_config_;
  OutputConfig output_config_;
  ModelSlot slot_;
  LearnerThread learner_;
  std::unique_ptr<JsonSender> output_;  // created by start(); its target may change
  std::atomic<bool> output_detections_{false};
  std::mutex reconfigure_mutex_;
  LabelGeneratorOptions pending_labels_;  // guarded by reconfigure_mutex_
  std::atomic<bool> labels_pending_{false};
  LiveFeed* feed_ = nullptr;
  std::size_t view_points_ = 4000;
  std::unique_ptr<UdpSource> odometry_source_;
  std::uint16_t odometry_port_ = 0;

  SpscQueue<Revolution> revolutions_;
  SpscQueue<Bundle> frames_;
  SpscQueue<Odometry> odometry_;            // odometry receiver -> tracker
  SpscQueue<Odometry> detection_odometry_;  // odometry receiver -> 3D detection (static map)
  // Hokuyo: the client's thread pushes scans, the legs thread detects, the tracker merges.
  HokuyoConfig hokuyo_config_;
  SpscQueue<LaserScan> scans_;
  SpscQueue<DetectionFrame> leg_frames_;
  std::unique_ptr<hokuyo::Client> hokuyo_;
  std::shared_ptr<const LegForest> leg_model_;
  // Xtion: OpenNI2's frame thread fills the client's pool, the upper-body thread detects.
  XtionConfig xtion_config_;
  SpscQueue<DetectionFrame> body_frames_;
  std::unique_ptr<xtion::Client> xtion_;
  std::shared_ptr<const UpperBodyTemplate> body_template_;
  Doorbell depth_bell_;        // rung by the Xtion client (and stop): wakes upper-body detection
  Doorbell scans_bell_;        // rung by the Hokuyo client (and stop): wakes leg detection
  Doorbell revolutions_bell_;  // rung by the assembly thread (and stop): wakes detection
  Doorbell tracker_bell_;      // rung by detection, the odometry receiver (and stop): wakes the tracker

  std::atomic<bool> stop_detection_{false}, stop_tracker_{false}, stop_odometry_{false}, stop_legs_{false},
      stop_body_{false};
  std::atomic<bool> detection_done_{false}, legs_done_{true}, body_done_{true};
  std::atomic<std::uint64_t> leg_frames_dropped_{0}, body_frames_dropped_{0};
  std::atomic<std::uint64_t> revolutions_received_{0}, revolutions_dropped_{0}, frames_dropped_{0};
  std::atomic<std::uint64_t> odometry_received_{0}, odometry_refused_{0}, odometry_dropped_{0};
  std::array<std::atomic<std::uint64_t>, kOdometryCheckCount> odometry_checks_{};  // by OdometryCheck
  OdometryLimits odometry_limits_;
  std::atomic<std::int64_t> detection_heartbeat_ns_{0}, tracker_heartbeat_ns_{0}, odometry_heartbeat_ns_{0},
      legs_heartbeat_ns_{0}, body_heartbeat_ns_{0};
  // The newest sensor-data stamp (revolution ends, scans): the data timeline's "now".
  std::atomic<TimeNs> data_clock_ns_{0};
  TimelineRestart reference_restart_;  // of the revolutions, on the VLP-16 thread (on_revolution)
  mutable std::mutex timeline_mutex_;
  DataTimeline timeline_;  // of the VLP-16's packets
  LatencyRecorder detection_latency_, revolution_age_, tracking_latency_, leg_latency_, body_latency_;

  mutable std::mutex snapshot_mutex_;  // guards the two published parts below; held only to copy
  PerceptionSnapshot detection_part_;  // written by the detection thread
  PerceptionSnapshot tracker_part_;    // written by the tracker thread
  PerceptionSnapshot legs_part_;       // written by the legs thread
  PerceptionSnapshot body_part_;       // written by the upper-body thread

  std::thread detection_thread_, tracker_thread_, odometry_thread_, legs_thread_, body_thread_;
  bool started_ = false;
};

// The "perception" object of GET /status.
std::string perception_status_json(const PerceptionSnapshot& s);
// The "hokuyo", "legs", "xtion", "upper_body" and "merge" objects of the perception status, as
// one JSON object.
std::string sensor_status_json(const PerceptionSnapshot& s);
// The periodic statistics line of the learning loop.
std::string perception_stats_line(const PerceptionSnapshot& s);

}  // namespace motl::daemon
