#include "offline_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "cluster_truth.hpp"
#include "recorded_scans.hpp"
#include "motl/core/batch_learner.hpp"
#include "motl/core/model_slot.hpp"
#include "motl/core/leg_detector.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "recorded_depth.hpp"
#include "motl/daemon/leg_model_file.hpp"
#include "motl/daemon/learner_thread.hpp"
#include "motl/daemon/model_store.hpp"
#include "motl/daemon/perception_stages.hpp"

namespace motl::tools {

namespace fs = std::filesystem;

std::vector<Odometry> read_odometry_csv(const fs::path& path) {
  std::vector<Odometry> out;
  std::ifstream in(path);
  if (!in) return out;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 || line.empty()) continue;  // header
    Odometry o;
    char comma = 0;
    std::istringstream s(line);
    s >> o.stamp_ns >> comma >> o.x_m >> comma >> o.y_m >> comma >> o.yaw_rad >> comma >> o.forward_mps >> comma >>
        o.left_mps >> comma >> o.yaw_rate_radps;
    if (!s) throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": malformed odometry line");
    o.has_velocity = true;
    out.push_back(o);
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

// What each cluster that became a sample really was.
class LabelAudit {
 public:
  void record(std::uint64_t cluster_id, const ClusterTruth& truth) {
    truth_[cluster_id] = {truth.majority_class, truth.best_person != 0, truth.best_iou > 0.5};
  }
  // Counts wrong labels among `samples` (+1 on a non-person, -1 on a person).
  std::size_t wrong(const std::vector<Sample>& samples, std::int8_t label) const {
    std::size_t n = 0;
    for (const Sample& s : samples) {
      const auto it = truth_.find(s.cluster_id);
      if (it == truth_.end()) continue;
      if ((label > 0) != (it->second.cls == sim::ObjectClass::kPerson)) ++n;
    }
    return n;
  }
  // The samples whose cluster matches a person's box as the evaluation does (IoU > 0.5).
  std::size_t matching_person(const std::vector<Sample>& samples) const {
    std::size_t n = 0;
    for (const Sample& s : samples) {
      const auto it = truth_.find(s.cluster_id);
      n += it != truth_.end() && it->second.matches_person ? 1 : 0;
    }
    return n;
  }
  // The wrong positives among `positives` by class, and those overlapping a person.
  void describe_wrong_positives(const std::vector<Sample>& positives, IterationRecord& record) const {
    for (const Sample& s : positives) {
      const auto it = truth_.find(s.cluster_id);
      if (it == truth_.end() || it->second.cls == sim::ObjectClass::kPerson) continue;
      const auto c = static_cast<std::size_t>(it->second.cls);
      ++record.wrong_positive_classes[std::min(c, record.wrong_positive_classes.size() - 1)];
      if (it->second.touches_person) ++record.wrong_positives_touching_person;
    }
  }

 private:
  struct Truth {
    sim::ObjectClass cls = sim::ObjectClass::kNone;
    bool touches_person = false;
    bool matches_person = false;  // IoU > 0.5 with a person's (strict) box
  };
  std::unordered_map<std::uint64_t, Truth> truth_;
};

void print_progress(double fraction, const OfflineRunResult& r) {
  const int width = 30;
  const int filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  revolutions %llu  trajectories %llu  samples +%llu -%llu  iteration %u",
               filled, "==============================", width - filled, "", 100.0 * fraction,
               static_cast<unsigned long long>(r.revolutions), static_cast<unsigned long long>(r.trajectories),
               static_cast<unsigned long long>(r.positives_seen), static_cast<unsigned long long>(r.negatives_seen),
               r.final_iteration);
}

}  // namespace

OfflineRunResult run_recording(const std::string& recording_dir, const OfflineRunOptions& options,
                               const ClusterObserver& observer) {
  OfflineRunResult result;
  std::unique_ptr<LabelledRevolutionSource> source = open_recording(recording_dir, /*require_hits=*/false);
  const std::vector<Odometry> odometry =
      options.use_odometry ? read_odometry_csv(fs::path(recording_dir) / "odom.csv") : std::vector<Odometry>{};
  std::size_t next_odometry = 0;
  std::uintmax_t pcap_bytes = 0;
  {
    std::error_code ec;
    pcap_bytes = fs::file_size(fs::path(recording_dir) / "vlp16.pcap", ec);
    if (ec) pcap_bytes = fs::file_size(fs::path(recording_dir) / "revolutions.bin", ec) / 6;  // ~19 B a point
  }
  // Each data packet is ~1.26 kB on disk and a revolution ~75 packets: enough for a progress bar.
  const double expected_revolutions = std::max(1.0, static_cast<double>(pcap_bytes) / (1264.0 * 75.4));

  daemon::Detection3dStage detection(options.perception.detection);
  daemon::TrackingStage tracking(options.perception.tracking);
  // The 2D teacher, when the label mode has it: DIR/hokuyo.scip through the leg detector.
  const bool use_legs = uses_detector(options.perception.tracking.labels.mode, DetectorId::kLegs2d);
  std::unique_ptr<RecordedScans> scans;
  std::unique_ptr<LegDetector> legs;
  if (use_legs) {
    if (!RecordedScans::exists(recording_dir))
      throw std::runtime_error(std::string("mode ") + to_string(options.perception.tracking.labels.mode) + " needs " +
                               recording_dir + "/hokuyo.scip (a recording with the Hokuyo) or laser_scans.bin (scans "
                               "imported from a bag)");
    scans = std::make_unique<RecordedScans>(recording_dir);
    legs = std::make_unique<LegDetector>(daemon::load_leg_model(options.perception.leg_model_path),
                                         options.perception.hokuyo_mount, options.perception.legs);
  }
  // The RGB-D teacher, when the label mode has it: DIR/xtion.oni through the upper-body detector.
  const bool use_bodies = uses_detector(options.perception.tracking.labels.mode, DetectorId::kUpperBodyRgbd);
  std::unique_ptr<RecordedDepth> depth;
  std::unique_ptr<UpperBodyDetector> bodies;
  if (use_bodies) {
    if (!RecordedDepth::exists(recording_dir))
      throw std::runtime_error(std::string("mode ") + to_string(options.perception.tracking.labels.mode) + " needs " +
                               recording_dir + "/xtion.oni and xtion_frames.csv (a recording made with --xtion)");
    depth = std::make_unique<RecordedDepth>(recording_dir);
    bodies = std::make_unique<UpperBodyDetector>(daemon::load_upper_body_template(options.perception.upper_body_template_path),
                                                 options.perception.xtion_mount, options.perception.upper_body);
  }
  LaserScan scan;
  DepthImage image;
  std::int64_t model_iteration = -1;  // of the model the last 3D frame was classified with
  // Each static detector's frames up to `stamp_ns` and the first one after it (so the merger can
  // release the 3D frame of that stamp at once) go to the tracking stage.
  auto add_static_frames_until = [&](TimeNs stamp_ns) {
    TimeNs next_ns = 0;
    bool passed = false;
    while (scans && !passed && scans->peek_stamp(next_ns)) {
      passed = next_ns > stamp_ns;
      scans->next(scan);
      DetectionFrame frame = legs->detect(scan);
      ++result.leg_scans;
      result.leg_detections += frame.detections.size();
      if (options.on_detections) options.on_detections(frame, model_iteration);
      tracking.add(std::move(frame));
    }
    passed = false;
    while (depth && !passed && depth->peek_stamp(next_ns)) {
      passed = next_ns > stamp_ns;
      depth->next(image);
      DetectionFrame frame = bodies->detect(image);
      ++result.depth_frames;
      result.upper_body_detections += frame.detections.size();
      if (options.on_detections) options.on_detections(frame, model_iteration);
      tracking.add(std::move(frame));
    }
  };
  LearnerOptions learner_options = options.perception.learner.learner;
  BatchLearner learner(learner_options);
  ModelSlot slot;
  std::unique_ptr<daemon::LearnerThread> learner_thread;
  if (!options.deterministic) {
    daemon::LearnerThreadOptions thread_options = options.perception.learner;
    thread_options.save_every_iteration = true;
    learner_thread = std::make_unique<daemon::LearnerThread>(thread_options, slot, options.out_dir);
    learner_thread->start();
  }
  std::shared_ptr<const Model> model;
  LabelAudit audit;
  TimeNs first_ns = 0;

  auto add_samples = [&](const std::vector<Sample>& samples, TimeNs now_ns) {
    for (const Sample& s : samples) {
      if (learner_thread) {
        while (!learner_thread->push(s)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      learner.add(s);
      if (!learner.iteration_due()) continue;
      if (options.stop_after_iterations != 0 && learner.state().iteration >= options.stop_after_iterations) continue;
      const Clock::time_point started = Clock::now();
      IterationReport report;
      model = learner.run_iteration(&report);
      IterationRecord record;
      record.iteration = report.iteration;
      record.positives = learner.state().positives.size();
      record.negatives = learner.state().negatives.size();
      record.wrong_positives = audit.wrong(learner.state().positives, 1);
      record.wrong_negatives = audit.wrong(learner.state().negatives, -1);
      std::vector<Sample> from_trajectories;
      for (const Sample& n : learner.state().negatives) {
        if (n.from_trajectory) from_trajectories.push_back(n);
      }
      record.trajectory_negatives = from_trajectories.size();
      record.wrong_trajectory_negatives = audit.wrong(from_trajectories, -1);
      record.negatives_matching_person = audit.matching_person(learner.state().negatives);
      audit.describe_wrong_positives(learner.state().positives, record);
      record.stability = report.stability;
      record.training_s = std::chrono::duration<double>(Clock::now() - started).count();
      record.recording_s = static_cast<double>(now_ns - first_ns) / 1e9;
      record.model = model;
      if (!options.out_dir.empty()) daemon::save_model(options.out_dir, *model, /*keep_iteration_copy=*/true);
      result.iterations.push_back(record);
    }
  };

  LabelledRevolution labelled;
  daemon::Detection3dOutput detected;
  while (source->next(labelled)) {
    const Revolution& revolution = labelled.revolution;
    if (result.revolutions == 0) first_ns = revolution.start_ns;
    result.has_truth = result.has_truth || labelled.labelled();
    // Odometry up to this revolution (plus a little: the tracker interpolates at its end).
    while (next_odometry < odometry.size() && odometry[next_odometry].stamp_ns <= revolution.end_ns + 50 * kNsPerMs) {
      detection.add_odometry(odometry[next_odometry]);  // the static map's poses
      tracking.add_odometry(odometry[next_odometry++]);
      ++result.odometry_messages;
    }
    if (learner_thread) model = slot.snapshot();
    detection.process(revolution, model.get(), detected);
    if (observer) observer(labelled, detection.clusters());
    if (labelled.labelled()) {
      const std::vector<VisiblePerson> people = visible_people(labelled);
      const auto& clusters = detection.clusters();
      for (std::size_t i = 0; i < clusters.size(); ++i) {
        const ClusterTruth truth = cluster_truth(labelled, clusters[i].point_indices, people);
        audit.record(detection.first_cluster_id() + i, truth);
      }
    }
    daemon::TrackingOutput tracked;
    model_iteration = detected.model_iteration;
    add_static_frames_until(detected.frame.stamp_ns);
    if (options.on_detections) options.on_detections(detected.frame, detected.model_iteration);
    tracking.add(detected.frame);
    if (tracking.process_ready(tracked) > 0 && options.on_tracks) options.on_tracks(tracking.tracker(), model_iteration);
    if (options.on_revolution_tracked)
      options.on_revolution_tracked(labelled, tracking.tracker(), tracked.trajectories, model_iteration);
    ++result.revolutions;
    result.clusters += detected.clusters;
    result.detections += detected.frame.detections.size();
    result.trajectories += tracked.trajectories.size();
    for (const TrajectoryDiagnostics& t : tracked.trajectories) {
      if (t.decision == TrajectoryDecision::kHuman) ++result.human_trajectories;
    }
    result.negatives_seen += detected.negatives.size();
    result.positives_seen += tracked.positives.size();
    // The order motld's tracker thread uses: the revolution's negatives, then the positives.
    add_samples(detected.negatives, revolution.end_ns);
    add_samples(tracked.positives, revolution.end_ns);
    result.final_iteration = learner_thread ? learner_thread->stats().iteration : learner.state().iteration;
    if (options.progress && result.revolutions % 50 == 0) {
      print_progress(std::min(1.0, static_cast<double>(result.revolutions) / expected_revolutions), result);
    }
    if (options.stop_after_iterations != 0 && result.final_iteration >= options.stop_after_iterations) break;
  }
  daemon::TrackingOutput tracked;
  tracking.finish(tracked);
  add_samples(tracked.positives, labelled.revolution.end_ns);
  result.positives_seen += tracked.positives.size();
  if (learner_thread) {
    learner_thread->wait_until_idle();  // the recording's last batches are trained, not abandoned
    learner_thread->stop();
    model = slot.snapshot();
    result.halted = learner_thread->stats().halted;
    result.final_iteration = learner_thread->stats().iteration;
  } else {
    result.halted = learner.state().halted;
    result.final_iteration = learner.state().iteration;
    if (!options.out_dir.empty()) daemon::save_learner_state(options.out_dir, learner.state());
  }
  result.final_model = model;
  if (options.progress) {
    print_progress(1.0, result);
    std::fputc('\n', stderr);
  }
  return result;
}

}  // namespace motl::tools
