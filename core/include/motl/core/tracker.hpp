#pragma once
// Multi-target, multi-sensor people tracker after bayestracking / bayes_people_tracker
// (tracking-and-detectors.md §1, original-implementation.md §6): CV model with UKF or EKF,
// per-detector Cartesian or polar observations, Mahalanobis gating, optimal nearest-neighbour
// association on sᵀS⁻¹s + ln|S|, track birth from candidate sequences (seq_size / seq_time) and
// deletion when var(x) + var(y) > std_limit².
//
// Frames. Detections arrive in the robot frame. Once odometry has been given (add_odometry), the
// tracker works in the odometry frame: each frame's detections are moved into it with the robot
// pose interpolated at the frame's stamp, so the robot's own motion is not mistaken for the
// people's. Without odometry it tracks in the robot frame (then the odometry frame *is* the
// robot frame in every field below).
//
// Polar observations are taken about the robot's pose at the frame's stamp (bayestracking's
// PolarModel::update(sx, sy, sφ)), not about the odometry origin as the original node did by
// passing (0, 0, 0): the sensor's bearing noise is then metric noise that grows with the distance
// to the robot, as it physically does, not with the distance to where the robot started.
//
// Time comes only from the frames' stamps. Every track is predicted to each frame's stamp in
// steps of at most max_predict_step_s (the original predicts at 30 Hz; because the per-step noise
// is G q Gᵀ, splitting the same interval into fewer steps would give less noise and change how
// long a lost track lives). A frame older than the last one processed is dropped and counted.
//
// Thread-compatible: owned by one thread (the tracker thread); no internal locking.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <deque>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "motl/core/assignment.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/odometry.hpp"
#include "motl/core/track_filter.hpp"

namespace motl {

enum class AssociationMethod : std::uint8_t { kOptimal, kGreedy };

// One detector as the tracker sees it (the `detectors:` entries of the original YAML).
struct DetectorTrackingOptions {
  ObservationModelType model = ObservationModelType::kCartesian;
  // Cartesian: σx, σy (m). Polar: σ_bearing (rad), σ_range (m) (the original's noise_params x, y).
  double noise_x = 0.1;
  double noise_y = 0.1;
  int seq_size = 4;          // detections needed for a new track
  double seq_time_s = 0.3;   // largest gap between consecutive detections of a candidate sequence
  // Initial standard deviations of a new track (flobot_tracking.h initialize()).
  double initial_position_std_m = 0.2;
  double initial_velocity_std_mps = 1.0;
};

// The authors' multisensor configuration (object3d_detector_ol_ms.yaml): 3D POLAR 0.1 rad /
// 0.1 m, seq 4 / 0.3 s; legs CARTESIAN 0.2 m, seq 5 / 0.2 s; upper body CARTESIAN 0.5 m,
// seq 5 / 0.2 s. Polar tracks start with P0 = diag(0.5², 1.5², 0.5², 1.5²), Cartesian ones with
// diag(0.2², 1², 0.2², 1²).
std::array<DetectorTrackingOptions, kDetectorCount> default_detector_tracking_options();

struct TrackerOptions {
  FilterType filter = FilterType::kUkf;
  double accel_std_x_mps2 = 1.4;  // cv_noise_params x, y
  double accel_std_y_mps2 = 1.4;
  double std_limit_m = 1.0;       // delete when var(x) + var(y) > std_limit²
  double gate = kGate2Dof;        // Mahalanobis distance, 2 dof, P = 0.01
  AssociationMethod association = AssociationMethod::kOptimal;
  double max_predict_step_s = 1.0 / 30.0;
  // Detections of one frame closer than this to an earlier one of the same frame are dropped as
  // duplicates (counted): identical detections would otherwise seed twin tracks.
  double duplicate_distance_m = 0.01;
  std::size_t max_history_entries = 3000;  // per track; when full the oldest entry is dropped
  std::size_t max_candidate_sequences = 256;  // when full the oldest sequence is dropped
  std::array<DetectorTrackingOptions, kDetectorCount> detectors = default_detector_tracking_options();
  OdometryBufferOptions odometry;
};

// One detection associated with a track (or that started it).
struct TrackObservation {
  DetectorId detector = DetectorId::kLidar3d;
  TimeNs stamp_ns = 0;
  Eigen::Vector2d position_robot_m = Eigen::Vector2d::Zero();  // as detected
  Eigen::Vector2d position_odom_m = Eigen::Vector2d::Zero();   // the detection in the odom frame
  // The track's filtered estimate right after this detection (odom frame).
  Eigen::Vector2d filtered_position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d filtered_velocity_mps = Eigen::Vector2d::Zero();
  double position_variance_m2 = 0.0;  // var(x) + var(y) after this detection
  double probability = -1.0;          // Detection::probability, untransformed
  std::uint64_t cluster_id = 0;       // 3D only
  std::shared_ptr<const FeatureVector> features;  // 3D only (shared with the detection)
  Box3 box;                           // 3D only, robot frame
  float above_gap_m = std::numeric_limits<float>::infinity();  // 3D only: Detection::above_gap_m
  bool on_static_structure = false;   // 3D only: Detection::on_static_structure
};

struct Track {
  std::uint64_t id = 0;  // sequential from 1, never reused
  GaussianState state;   // odom frame
  TimeNs born_ns = 0;
  TimeNs last_update_ns = 0;
  std::uint64_t updates = 0;  // detections associated, including the birth sequence
  std::array<std::uint64_t, kDetectorCount> updates_by_detector{};  // the same, per DetectorId
  DetectorId last_detector = DetectorId::kLidar3d;
  std::uint64_t last_cluster_id = 0;  // 0 when the last update was not a 3D cluster
  // Newest last. Bounded by max_history_entries: the oldest entries are dropped first and
  // counted in history_dropped (a track longer than ~5 min at 10 Hz keeps its last 5 min).
  std::deque<TrackObservation> history;
  std::uint64_t history_dropped = 0;
};

// A track's state for output, in both frames, at the tracker's current time.
struct TrackState {
  std::uint64_t id = 0;
  TimeNs stamp_ns = 0;  // time the state was predicted to (the last frame's stamp)
  Eigen::Vector2d position_odom_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_odom_mps = Eigen::Vector2d::Zero();
  Eigen::Matrix2d position_covariance_odom = Eigen::Matrix2d::Zero();
  // Robot frame at stamp_ns; velocity is over the ground, expressed in the robot's axes.
  Eigen::Vector2d position_robot_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_robot_mps = Eigen::Vector2d::Zero();
  TimeNs born_ns = 0;
  TimeNs last_update_ns = 0;
  std::uint64_t updates = 0;
  std::array<std::uint64_t, kDetectorCount> updates_by_detector{};  // which sensors saw it
  DetectorId last_detector = DetectorId::kLidar3d;
  std::uint64_t last_cluster_id = 0;
};

// Why a track ended.
enum class TrackEnd : std::uint8_t { kLost, kFlushed };

struct FinishedTrack {
  Track track;
  TimeNs ended_ns = 0;
  TrackEnd reason = TrackEnd::kLost;
};

// What one process() call did.
struct FrameResult {
  bool accepted = false;      // false: dropped (out of order or no odometry pose)
  std::size_t detections = 0;
  std::size_t associated = 0;
  std::size_t born = 0;
  std::size_t deleted = 0;
};

struct TrackerCounters {
  std::uint64_t frames = 0;
  std::uint64_t detections = 0;
  std::uint64_t out_of_order_frames = 0;   // stamp before the last processed frame: dropped
  std::uint64_t frames_without_pose = 0;   // odometry in use but no pose at the stamp: dropped
  std::uint64_t duplicate_detections = 0;
  std::uint64_t non_finite_detections = 0;
  std::uint64_t associated = 0;
  std::uint64_t births_suppressed = 0;     // unmatched but inside a track's gate: not a seed
  std::uint64_t births_refused_zero_dt = 0;  // a full sequence spanning no time (strands#112)
  std::uint64_t tracks_born = 0;
  std::uint64_t tracks_lost = 0;
  std::uint64_t sequences_evicted = 0;
  std::uint64_t odometry_refused = 0;
};

class Tracker {
 public:
  explicit Tracker(TrackerOptions options = {});

  // Feeds one odometry message. From the first accepted one on, tracking is in the odom frame
  // (live tracks are carried over with that message's pose; candidate sequences are dropped).
  // Give odometry before the frames it covers (the tracker thread merges by stamp).
  void add_odometry(const Odometry& odometry);

  // Predicts every track to frame.stamp_ns, associates and updates, starts and deletes tracks.
  // Feed every frame, empty ones too: they advance time, which is what deletes lost tracks.
  FrameResult process(const DetectionFrame& frame);
  // Predicts to stamp_ns and deletes lost tracks, without detections (no-op if not later).
  void advance_to(TimeNs stamp_ns);

  const std::vector<Track>& tracks() const { return tracks_; }
  std::vector<TrackState> track_states() const;
  // Tracks deleted since the last call, with their histories (for the label generator).
  std::vector<FinishedTrack> take_finished();
  // Ends every live track (kFlushed) so that take_finished() returns it: end of a replay, stop.
  void finish_all();
  // A new data timeline (the reference sensor's stamps started again further back, e.g. a
  // recording replayed again faster than real time): finish_all(), then forget the odometry and
  // the time, so that the new timeline's frames and odometry are taken. Ids and counters go on.
  void restart_timeline();

  TimeNs time_ns() const { return time_ns_; }
  bool uses_odometry() const { return !odometry_.empty(); }
  // Robot pose in the odom frame at time_ns() (identity without odometry).
  const Pose2d& robot_pose() const { return robot_pose_; }
  const TrackerCounters& counters() const { return counters_; }
  const TrackerOptions& options() const { return options_; }

 private:
  // A detection moved into the odom frame, with its observation model bound to the robot pose.
  struct Candidate {
    Detection detection;
    TimeNs stamp_ns = 0;  // the frame's stamp
    Eigen::Vector2d position_odom_m = Eigen::Vector2d::Zero();
    ObservationModel model;
    Eigen::Vector2d z = Eigen::Vector2d::Zero();   // observation under `model`
    Eigen::Matrix2d cartesian_R = Eigen::Matrix2d::Identity();  // R in the odom frame
  };
  using Sequence = std::vector<Candidate>;

  void predict_all(TimeNs stamp_ns);
  void delete_lost(TimeNs stamp_ns, FrameResult* result);
  ObservationModel model_for(DetectorId detector) const;
  void create_tracks(std::vector<Candidate>& unmatched, FrameResult& result);
  bool initialise(const Sequence& sequence, Track& track);  // takes the next id on success
  void record(Track& track, const Candidate& candidate, const Eigen::Vector2d& position_m,
              const Eigen::Vector2d& velocity_mps, double variance_m2) const;

  TrackerOptions options_;
  OdometryBuffer odometry_;
  std::vector<Track> tracks_;
  std::vector<Sequence> sequences_;
  std::vector<FinishedTrack> finished_;
  std::uint64_t next_id_ = 1;
  TimeNs time_ns_ = 0;
  bool started_ = false;
  Pose2d robot_pose_;
  TrackerCounters counters_;
};

}  // namespace motl
