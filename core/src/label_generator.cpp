#include "motl/core/label_generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_set>

#include "motl/core/cluster_features.hpp"

namespace motl {
namespace {

std::size_t index(DetectorId d) { return static_cast<std::size_t>(d); }

// The detector's transformation (paper: 0.5 for detectors without a score); negative = none.
double transformed(const TrackObservation& o, const LabelGeneratorOptions& options) {
  const DetectorProbabilityOptions& d = options.detectors[index(o.detector)];
  if (d.transform == ProbabilityTransform::kFixed) return d.fixed_probability;
  return std::isfinite(o.probability) ? o.probability : -1.0;
}

// The distinct 3D clusters with features on the track, in history order.
std::vector<const TrackObservation*> clusters_of(const Track& track) {
  std::vector<const TrackObservation*> out;
  std::unordered_set<std::uint64_t> ids;
  std::unordered_set<const FeatureVector*> unnamed;
  for (const TrackObservation& o : track.history) {
    if (o.detector != DetectorId::kLidar3d || !o.features) continue;
    const bool fresh = o.cluster_id != 0 ? ids.insert(o.cluster_id).second : unnamed.insert(o.features.get()).second;
    if (fresh) out.push_back(&o);
  }
  return out;
}

}  // namespace

const char* to_string(LabelMode mode) {
  switch (mode) {
    case LabelMode::k3dOnly: return "3d-only";
    case LabelMode::k3dPlus2d: return "3d+2d";
    case LabelMode::k3dPlusRgbd: return "3d+rgbd";
    case LabelMode::kAll: return "all";
  }
  return "unknown";
}

bool uses_detector(LabelMode mode, DetectorId detector) {
  switch (detector) {
    case DetectorId::kLidar3d: return true;
    case DetectorId::kLegs2d: return mode == LabelMode::k3dPlus2d || mode == LabelMode::kAll;
    case DetectorId::kUpperBodyRgbd: return mode == LabelMode::k3dPlusRgbd || mode == LabelMode::kAll;
  }
  return false;
}

const char* to_string(TrajectoryDecision decision) {
  switch (decision) {
    case TrajectoryDecision::kHuman: return "human";
    case TrajectoryDecision::kStatic: return "static";
    case TrajectoryDecision::kRejected: return "rejected";
    case TrajectoryDecision::kNotHuman: return "not_human";
  }
  return "unknown";
}

const char* to_string(DecisionReason reason) {
  switch (reason) {
    case DecisionReason::kMotion: return "motion";
    case DecisionReason::kProbability: return "probability";
    case DecisionReason::kMotionNotVetoed: return "motion_not_vetoed";
    case DecisionReason::kStaticDetector: return "static_detector";
    case DecisionReason::kStaticTrajectory: return "static_trajectory";
    case DecisionReason::kVetoed: return "vetoed";
    case DecisionReason::kNoStaticDetection: return "no_static_detection";
    case DecisionReason::kLowProbability: return "low_probability";
    case DecisionReason::kNotHumanMotion: return "not_human_motion";
    case DecisionReason::kTooShort: return "too_short";
    case DecisionReason::kStructure: return "structure";
  }
  return "unknown";
}

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The beam (index from beam_min_deg) that hit a box's top at horizontal range d, and d; false
// when the box has no height or sits at the sensor.
bool top_beam(const Box3& box, const Eigen::Vector2d& position_robot_m, const HumanExpertOptions& human, double& k,
              double& d) {
  if (!(box.max_m.z() > box.min_m.z()) || !(human.beam_step_deg > 0.0)) return false;
  d = (position_robot_m - Eigen::Vector2d(human.sensor_x_m, human.sensor_y_m)).norm();
  if (!(d >= 0.5)) return false;
  const double top_deg = std::atan2(static_cast<double>(box.max_m.z()) - human.sensor_z_m, d) / kDeg;
  k = std::round((top_deg - human.beam_min_deg) / human.beam_step_deg);
  return std::isfinite(k);
}

// Where beam k passes at range d.
double beam_z(double k, double d, const HumanExpertOptions& human) {
  const double deg = std::clamp(human.beam_min_deg + k * human.beam_step_deg, -89.0, 89.0);
  return human.sensor_z_m + d * std::tan(deg * kDeg);
}

// Beam k is the highest: none passes above it.
bool highest_beam(double k, const HumanExpertOptions& human) {
  return human.beam_min_deg + (k + 1.0) * human.beam_step_deg > human.beam_max_deg + 1e-9;
}

// A box whose top the highest beam hit: the field of view ends there, not the object.
bool cut_by_top_beam(const Box3& box, const Eigen::Vector2d& position_robot_m, const HumanExpertOptions& human) {
  double k = 0.0, d = 0.0;
  return top_beam(box, position_robot_m, human, k, d) && highest_beam(k, human);
}

// A cluster the positives may take (HumanExpertOptions positives_min_side_m,
// positives_off_static_map, positives_min_thickness_m, positives_below_top_beam): not thin on
// either side (passed by the volume filter's thin side alone), not on the static map, not flat
// like a wall, its top not where the highest beam passed.
bool full_bodied(const TrackObservation& o, const HumanExpertOptions& h) {
  if (h.positives_min_side_m > 0.0) {
    const float side = static_cast<float>(h.positives_min_side_m);
    const Eigen::Vector3f size = o.box.size_m();
    if (!(size.x() >= side && size.y() >= side)) return false;
  }
  if (h.positives_off_static_map && o.on_static_structure) return false;
  if (h.positives_min_thickness_m > 0.0 && !(horizontal_thickness_m(*o.features) >= h.positives_min_thickness_m)) {
    return false;
  }
  if (h.positives_below_top_beam && h.min_height_m > 0.0 && cut_by_top_beam(o.box, o.position_robot_m, h)) return false;
  return true;
}

}  // namespace

int provably_short(const Box3& box, const Eigen::Vector2d& position_robot_m, const HumanExpertOptions& human) {
  double k = 0.0, d = 0.0;
  if (!(human.min_height_m > 0.0) || !top_beam(box, position_robot_m, human, k, d)) return -1;
  if (highest_beam(k, human)) return -1;
  return beam_z(k + 1.0, d, human) < human.min_height_m - human.height_margin_m ? 1 : 0;
}

bool structure_above(const Box3& box, const Eigen::Vector2d& position_robot_m, float above_gap_m,
                     const HumanExpertOptions& human) {
  double k = 0.0, d = 0.0;
  if (!std::isfinite(above_gap_m) || !top_beam(box, position_robot_m, human, k, d)) return false;
  const double step_m = beam_z(k + 1.0, d, human) - beam_z(k, d, human);
  return above_gap_m <= 1.5 * step_m;
}

TrajectoryMotion trajectory_motion(const Track& track, const HumanExpertOptions& human) {
  TrajectoryMotion m;
  const auto& h = track.history;
  if (h.empty()) return m;
  std::size_t in_range = 0;
  double speed_sum = 0.0;
  double variance_sum = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (i > 0) m.path_length_m += (h[i].filtered_position_m - h[i - 1].filtered_position_m).norm();
    const double speed = h[i].filtered_velocity_mps.norm();  // the true speed, not |vx + vy|
    speed_sum += speed;
    variance_sum += h[i].position_variance_m2;
    in_range += speed >= human.min_speed_mps && speed <= human.max_speed_mps ? 1 : 0;
    if (h[i].detector == DetectorId::kLidar3d) {
      const int short_frame = provably_short(h[i].box, h[i].position_robot_m, human);
      if (short_frame >= 0) ++m.height_frames;
      if (short_frame == 1) ++m.short_frames;
      ++m.lidar_frames;
      if (structure_above(h[i].box, h[i].position_robot_m, h[i].above_gap_m, human)) ++m.structure_frames;
    }
  }
  const auto n = static_cast<double>(h.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const TrackObservation& o : h) mean += o.filtered_position_m;
  mean /= n;
  for (const TrackObservation& o : h) m.extent_m = std::max(m.extent_m, (o.filtered_position_m - mean).norm());
  m.mean_speed_mps = speed_sum / n;
  m.mean_variance_m2 = variance_sum / n;
  m.in_range_fraction = static_cast<double>(in_range) / n;
  m.duration_s = static_cast<double>(h.back().stamp_ns - h.front().stamp_ns) * 1e-9;
  return m;
}

bool moves_like_person(const TrajectoryMotion& m, const HumanExpertOptions& o) {
  return m.path_length_m >= o.min_path_m && m.extent_m >= o.min_extent_m && m.mean_speed_mps >= o.min_speed_mps &&
         m.mean_speed_mps <= o.max_speed_mps && m.in_range_fraction >= o.min_in_range_fraction;
}

bool is_static_trajectory(const TrajectoryMotion& m, const StaticExpertOptions& o) {
  return m.extent_m <= o.max_extent_m && m.mean_speed_mps <= o.max_speed_mps && m.duration_s >= o.min_duration_s;
}

std::vector<const TrackObservation*> sample_clusters(const std::vector<const TrackObservation*>& clusters,
                                                     const TrajectorySampling& sampling) {
  std::vector<const TrackObservation*> spaced;
  if (sampling.interval_s > 0.0 && !clusters.empty()) {
    const auto interval_ns = static_cast<TimeNs>(sampling.interval_s * 1e9);
    TimeNs next_ns = clusters.front()->stamp_ns;
    for (const TrackObservation* o : clusters) {
      if (o->stamp_ns < next_ns) continue;
      spaced.push_back(o);
      next_ns = o->stamp_ns + interval_ns;
    }
  } else {
    spaced = clusters;
  }
  if (sampling.max_samples == 0 || spaced.size() <= sampling.max_samples) return spaced;
  std::vector<const TrackObservation*> out;
  out.reserve(sampling.max_samples);
  for (std::size_t k = 0; k < sampling.max_samples; ++k) out.push_back(spaced[k * spaced.size() / sampling.max_samples]);
  return out;
}

TrajectoryLabels label_trajectory(const Track& track, const LabelGeneratorOptions& options) {
  TrajectoryLabels out;
  TrajectoryDiagnostics& d = out.diagnostics;
  d.track_id = track.id;
  if (!track.history.empty()) {
    d.start_ns = track.history.front().stamp_ns;
    d.end_ns = track.history.back().stamp_ns;
  }

  // Eq. 1–3 as a sum of log-odds over every detection of the mode's detectors (kSum), or the
  // mean log-odds of each detector's detections, summed over the detectors (kMean).
  const double c = std::clamp(options.probability_clamp, 0.5, 1.0 - 1e-12);
  bool classifier = false;  // some 3D detection was classified (iteration >= 1)
  std::size_t static_detections = 0;
  std::array<double, kDetectorCount> log_odds{};
  std::array<std::size_t, kDetectorCount> used{};
  double lidar_p_sum = 0.0;
  std::size_t lidar_p = 0;
  for (const TrackObservation& o : track.history) {
    if (!uses_detector(options.mode, o.detector)) continue;
    ++d.detections[index(o.detector)];
    if (o.detector != DetectorId::kLidar3d) ++static_detections;
    if (o.detector == DetectorId::kLidar3d && o.probability >= 0.0 && std::isfinite(o.probability)) {
      classifier = true;
      lidar_p_sum += o.probability;
      ++lidar_p;
    }
    const double p = transformed(o, options);
    if (p < 0.0) continue;
    const double pc = std::clamp(p, 1.0 - c, c);
    log_odds[index(o.detector)] += std::log(pc / (1.0 - pc));
    ++used[index(o.detector)];
    ++d.probabilities_used;
  }
  for (std::size_t k = 0; k < kDetectorCount; ++k) {
    if (used[k] == 0) continue;
    d.log_odds += options.evidence == EvidenceRule::kMean ? log_odds[k] / static_cast<double>(used[k]) : log_odds[k];
  }
  if (lidar_p > 0) d.mean_lidar_probability = lidar_p_sum / static_cast<double>(lidar_p);
  if (d.probabilities_used > 0) d.probability = 1.0 / (1.0 + std::exp(-d.log_odds));
  const bool confident = d.probabilities_used > 0 && d.probability >= options.sigma_t;  // Eq. 4

  d.motion = trajectory_motion(track, options.human);
  const bool too_short = options.human.min_height_m > 0.0 && d.motion.height_frames > 0 &&
                         d.motion.short_share() > options.human.max_short_share;
  const bool structure = options.human.max_structure_share > 0.0 && d.motion.lidar_frames > 0 &&
                         d.motion.structure_share() > options.human.max_structure_share;
  const bool walks = moves_like_person(d.motion, options.human);
  const bool moving = walks && !too_short && !structure;
  const DecisionReason not_moving = !walks     ? DecisionReason::kNotHumanMotion
                                    : too_short ? DecisionReason::kTooShort
                                    : structure ? DecisionReason::kStructure
                                                : DecisionReason::kNotHumanMotion;
  auto decide = [&](TrajectoryDecision decision, DecisionReason reason) {
    d.decision = decision;
    d.reason = reason;
  };
  if (options.mode == LabelMode::k3dOnly) {
    if (!classifier) {
      moving ? decide(TrajectoryDecision::kHuman, DecisionReason::kMotion)
             : decide(TrajectoryDecision::kRejected, not_moving);
    } else if (confident && !options.require_motion) {
      decide(TrajectoryDecision::kHuman, DecisionReason::kProbability);
    } else if (moving) {
      d.probability >= options.motion_veto_probability
          ? decide(TrajectoryDecision::kHuman, DecisionReason::kMotionNotVetoed)
          : decide(TrajectoryDecision::kRejected, DecisionReason::kVetoed);
    } else {
      decide(TrajectoryDecision::kRejected,
             not_moving == DecisionReason::kNotHumanMotion ? DecisionReason::kLowProbability : not_moving);
    }
  } else if (static_detections < std::max<std::size_t>(options.min_static_detections, 1) ||
             static_cast<double>(static_detections) <
                 options.min_static_share * static_cast<double>(static_detections + d.detections[index(DetectorId::kLidar3d)])) {
    decide(TrajectoryDecision::kRejected, DecisionReason::kNoStaticDetection);
  } else if (!classifier) {
    decide(TrajectoryDecision::kHuman, DecisionReason::kStaticDetector);
  } else {
    confident ? decide(TrajectoryDecision::kHuman, DecisionReason::kProbability)
              : decide(TrajectoryDecision::kRejected, DecisionReason::kLowProbability);
  }
  // N-expert: a static trajectory the classifier rejects gives human-sized negatives (never at
  // iteration 0, never one a static detector saw).
  const StaticExpertOptions& st = options.static_expert;
  if (d.decision != TrajectoryDecision::kHuman && st.enabled && classifier && static_detections == 0 &&
      d.detections[index(DetectorId::kLidar3d)] >= st.min_detections &&
      d.mean_lidar_probability <= st.max_probability && is_static_trajectory(d.motion, st)) {
    decide(TrajectoryDecision::kStatic, DecisionReason::kStaticTrajectory);
  }

  std::vector<const TrackObservation*> clusters = clusters_of(track);
  d.clusters = clusters.size();
  if (options.human.structure_as_negatives && d.decision == TrajectoryDecision::kRejected &&
      d.reason == DecisionReason::kStructure) {
    // Only the frames that had structure above them.
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                  [&](const TrackObservation* o) {
                                    return !structure_above(o->box, o->position_robot_m, o->above_gap_m, options.human);
                                  }),
                   clusters.end());
    if (!clusters.empty()) decide(TrajectoryDecision::kNotHuman, d.reason);
  }
  // In every mode: a static detector's trajectory holds the same merges (a sitter's bench, the
  // wall a walker passes, a trolley's pusher) as a mover's.
  if (options.human.positives_reach_height && d.decision == TrajectoryDecision::kHuman &&
      options.human.min_height_m > 0.0) {
    // Only the frames in which a return reached adult height.
    const float reach = static_cast<float>(options.human.min_height_m - options.human.height_margin_m);
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                  [&](const TrackObservation* o) { return !(o->box.max_m.z() >= reach); }),
                   clusters.end());
  }
  if (options.human.positives_without_structure && d.decision == TrajectoryDecision::kHuman &&
      options.human.max_structure_share > 0.0) {
    // Not the frames with structure right above the cluster.
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                  [&](const TrackObservation* o) {
                                    return structure_above(o->box, o->position_robot_m, o->above_gap_m, options.human);
                                  }),
                   clusters.end());
  }
  if (d.decision == TrajectoryDecision::kHuman) {
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                  [&](const TrackObservation* o) { return !full_bodied(*o, options.human); }),
                   clusters.end());
  }
  if (d.decision == TrajectoryDecision::kRejected) return out;
  const bool human = d.decision == TrajectoryDecision::kHuman;
  const std::vector<const TrackObservation*> chosen = sample_clusters(clusters, options.sampling);
  out.samples.reserve(chosen.size());
  for (const TrackObservation* o : chosen) {
    Sample s;
    s.features = *o->features;
    s.label = human ? std::int8_t{1} : std::int8_t{-1};
    s.stamp_ns = o->stamp_ns;
    s.source_id = human ? track.id : o->cluster_id;
    s.cluster_id = o->cluster_id;
    s.from_trajectory = true;
    out.samples.push_back(s);
  }
  d.samples = out.samples.size();
  return out;
}

Sample volume_filter_negative(const FeatureVector& features, TimeNs stamp_ns, std::uint64_t cluster_id) {
  Sample s;
  s.features = features;
  s.label = -1;
  s.stamp_ns = stamp_ns;
  s.source_id = cluster_id;
  s.cluster_id = cluster_id;
  return s;
}

}  // namespace motl
