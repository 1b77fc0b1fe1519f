#pragma once
// The learning loop on a recording, in one process, as fast as the machine allows: the same
// stages motld runs in its threads (daemon/perception_stages.hpp), fed in recording order.
// Used by `motl run` and `motl eval`.
//
// Deterministic mode trains synchronously at each iteration boundary (BatchLearner::run_iteration),
// so two runs over the same recording give byte-identical models. Otherwise the learner thread
// trains in the background as in motld, and detection continues with the previous model.
//
// When the recording has ground truth (vlp16_hits.bin), every sample's cluster is audited: a
// positive whose cluster mostly hit something other than a person is a wrong label.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "labelled_revolutions.hpp"
#include "motl/core/detector3d.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/tracker.hpp"
#include "motl/daemon/perception_config.hpp"

namespace motl::tools {

struct OfflineRunOptions {
  daemon::PerceptionOptions perception;
  bool deterministic = true;
  bool use_odometry = true;            // DIR/odom.csv when present
  std::filesystem::path out_dir;       // models and the sample store; empty = keep nothing on disk
  std::uint32_t stop_after_iterations = 0;  // 0 = run to the end of the recording
  bool progress = true;                // progress bar on stderr
  // What motld sends as its output (README "Output"), in the order it sends it: the tracker after
  // each tracked frame, and every detection frame (3D revolution, leg scan, depth frame) as it
  // enters the tracker, each with the iteration of the 3D model in use (-1: none).
  std::function<void(const Tracker&, std::int64_t model_iteration)> on_tracks;
  std::function<void(const DetectionFrame&, std::int64_t model_iteration)> on_detections;
  // After each revolution has been tracked: the revolution (with its truth when the recording
  // has it), the tracker, the trajectories that ended and the iteration of the 3D model in use.
  std::function<void(const LabelledRevolution&, const Tracker&, const std::vector<TrajectoryDiagnostics>&,
                     std::int64_t model_iteration)>
      on_revolution_tracked;
};

struct IterationRecord {
  std::uint32_t iteration = 0;
  std::size_t positives = 0;           // in the training set of this iteration
  std::size_t negatives = 0;
  std::size_t wrong_positives = 0;     // positives whose cluster was not a person (with truth)
  std::size_t wrong_negatives = 0;     // negatives whose cluster was a person (with truth)
  std::size_t trajectory_negatives = 0;  // negatives from trajectories (Sample::from_trajectory)
  std::size_t wrong_trajectory_negatives = 0;  // ... whose cluster was a person
  std::size_t negatives_matching_person = 0;   // negatives whose cluster matches a person's box (IoU > 0.5)
  // The wrong positives by what most of their cluster's points hit (sim::ObjectClass values), and
  // how many of them overlap a person's box (a sitter on a bench, a trolley's pusher).
  std::array<std::size_t, 16> wrong_positive_classes{};
  std::size_t wrong_positives_touching_person = 0;
  double stability = 0.0;
  double training_s = 0.0;
  double recording_s = 0.0;            // recording time at which the iteration was due
  std::shared_ptr<const Model> model;
};

struct OfflineRunResult {
  std::vector<IterationRecord> iterations;  // deterministic mode only
  std::uint64_t revolutions = 0;
  std::uint64_t clusters = 0;
  std::uint64_t detections = 0;
  std::uint64_t trajectories = 0;
  std::uint64_t human_trajectories = 0;
  std::uint64_t positives_seen = 0;
  std::uint64_t negatives_seen = 0;
  std::uint64_t odometry_messages = 0;
  std::uint64_t leg_scans = 0;           // Hokuyo scans through the leg detector (modes with legs)
  std::uint64_t leg_detections = 0;      // people the leg detector found in them
  std::uint64_t depth_frames = 0;        // Xtion frames through the upper-body detector (modes with it)
  std::uint64_t upper_body_detections = 0;
  bool has_truth = false;
  bool halted = false;
  std::uint32_t final_iteration = 0;
  std::shared_ptr<const Model> final_model;
};

// Called once per revolution with its clusters (for evaluation's baseline sampling).
using ClusterObserver = std::function<void(const LabelledRevolution&, const std::vector<Cluster3d>&)>;

// Throws std::runtime_error on unreadable inputs.
OfflineRunResult run_recording(const std::string& recording_dir, const OfflineRunOptions& options,
                               const ClusterObserver& observer = {});

// DIR/odom.csv (tools/sim/FORMATS.md), or empty when the file does not exist. Throws on a
// malformed line, naming it.
std::vector<Odometry> read_odometry_csv(const std::filesystem::path& path);

}  // namespace motl::tools
