#pragma once
// The two stages of the learning loop between the VLP-16 assembler and the learner, written
// once and used by motld's threads, `motl run` and `motl eval` alike (the same logic in one
// place): 3D detection + classification, and tracking + labelling.
//
//   Detection3dStage   revolution -> clusters (core Detector3d) -> human-sized clusters
//                      classified with the current model -> DetectionFrame (robot frame),
//                      plus a few volume-filter negatives per revolution
//   TrackingStage      DetectionFrame + odometry -> Tracker -> finished trajectories ->
//                      label generator (Eq. 1-4) -> positive samples
//
// Thread-safety: each stage is owned by one thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/detector3d.hpp"
#include "motl/core/frame_merger.hpp"
#include "motl/core/label_generator.hpp"
#include "motl/core/odometry.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/tracker.hpp"

namespace motl::daemon {

struct Detection3dStageOptions {
  Detection3dOptions detection;
  // Clusters failing the volume filter become negative samples (Yan et al. §III-C). A revolution
  // holds dozens (walls, furniture); this many per revolution, spread over them and rotating
  // from one revolution to the next, keep the negatives varied without flooding the learner.
  std::size_t negatives_per_revolution = 4;
  std::uint32_t min_negative_points = 10;  // smaller clusters are mostly noise, not objects
  // Human-sized clusters on static structure (Cluster3d::on_static_structure: a chair, a bench's
  // end, a pillar, a parked trolley) become negatives too, this many per revolution, ahead of
  // the volume filter's. 0: none (the paper: only volume-filter negatives).
  std::size_t structure_negatives_per_revolution = 0;
};

struct Detection3dOutput {
  DetectionFrame frame;            // the human-sized clusters, robot frame, at the revolution's end
  std::vector<Sample> negatives;   // volume-filter and static-structure negatives
  std::size_t clusters = 0;        // all clusters of the revolution
  bool pose = false;               // the robot's pose was known (static map in use)
  std::size_t static_points = 0;   // points on the static map's structure
  std::int64_t model_iteration = -1;  // of the classifier used, -1 = none yet
};

class Detection3dStage {
 public:
  explicit Detection3dStage(Detection3dStageOptions options = {});
  // Odometry for the static map (separated segmentation): the robot's pose is interpolated at
  // the revolution's first and last firing. Without odometry the map is off.
  void add_odometry(const Odometry& odometry) { odometry_.add(odometry); }
  // A new data timeline (TimelineRestart): the odometry and the static map start afresh.
  void restart_timeline() {
    odometry_.clear();
    detector_.restart_timeline();
  }
  // `model` may be nullptr (no classifier yet): detections then carry probability -1.
  void process(const Revolution& revolution, const Model* model, Detection3dOutput& out);
  // The clusters of the last process() call (indices into that revolution's points).
  const std::vector<Cluster3d>& clusters() const { return *clusters_; }
  // Cluster id given to clusters()[0] in the last call; ids are consecutive in cluster order.
  std::uint64_t first_cluster_id() const { return first_cluster_id_; }

 private:
  Detection3dStageOptions options_;
  Detector3d detector_;
  OdometryBuffer odometry_;
  const std::vector<Cluster3d>* clusters_ = nullptr;
  std::uint64_t next_cluster_id_ = 1;
  std::uint64_t first_cluster_id_ = 1;
  std::uint64_t revolutions_ = 0;
};

struct TrackingStageOptions {
  TrackerOptions tracker;
  LabelGeneratorOptions labels;
  FrameMergerOptions merge;
};

struct TrackingOutput {
  std::vector<Sample> positives;                  // of the trajectories that ended
  std::vector<TrajectoryDiagnostics> trajectories;
};

// Several detectors: their frames go through add(), which merges them in stamp order
// (FrameMerger: a short reorder window on data time), and process_ready() tracks what the merger
// releases. Only the detectors of the label mode feed the tracker (the paper's "3D LiDAR only"
// tracks with the 3D detector alone); frames of the others are ignored and counted.
class TrackingStage {
 public:
  explicit TrackingStage(TrackingStageOptions options = {});
  void add_odometry(const Odometry& odometry) { tracker_.add_odometry(odometry); }
  // Tracks the frame now, bypassing the merger; trajectories it ended are labelled into `out`
  // (appended). For a single detector whose frames come in order.
  FrameResult process(const DetectionFrame& frame, TrackingOutput& out);
  // Queues a frame for merging; false when it is ignored (detector outside the mode) or late.
  bool add(DetectionFrame frame);
  // Tracks every frame the merger releases now; returns how many.
  std::size_t process_ready(TrackingOutput& out);
  // Tracks every queued frame, then ends every live track and labels it (end of a recording, stop).
  void finish(TrackingOutput& out);
  // A new data timeline (TimelineRestart): tracks every queued frame and ends every live track
  // as finish() does, then the tracker and the merger start afresh. Returns the frames tracked.
  std::size_t restart_timeline(TrackingOutput& out);
  const Tracker& tracker() const { return tracker_; }
  const FrameMerger& merger() const { return merger_; }
  std::uint64_t ignored_frames() const { return ignored_frames_; }
  const TrackingStageOptions& options() const { return options_; }
  // Thresholds for the trajectories that end from now on (a live reload); the label mode, which
  // decides which detectors feed the tracker, stays.
  void set_label_options(const LabelGeneratorOptions& labels) {
    const LabelMode mode = options_.labels.mode;
    options_.labels = labels;
    options_.labels.mode = mode;
  }

 private:
  void label_finished(TrackingOutput& out);

  TrackingStageOptions options_;
  Tracker tracker_;
  FrameMerger merger_;
  std::uint64_t ignored_frames_ = 0;
};

// The output datagrams (README "Output"): one JSON object per line-free document.
std::string tracks_json(const Tracker& tracker, std::int64_t model_iteration);
std::string detections_json(const DetectionFrame& frame, std::int64_t model_iteration);

}  // namespace motl::daemon
