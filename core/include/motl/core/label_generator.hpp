#pragma once
// The label generator G of Yan et al. (IROS 2018 §III-C): a finished trajectory's detections by
// all detectors give its probability of being a person,
//
//   odds = Π_i Π_j P(y|x_i,d_j) / (1 − P(y|x_i,d_j))          (Eq. 1–2)
//   P(Y_T|X_T,D) = odds / (1 + odds)                          (Eq. 3)
//
// and the 3D clusters of a trajectory with P >= σ_t (0.7, Eq. 4) become positive samples.
// Negatives are the clusters that fail the volume filter (volume_filter_negative()), the
// clusters of static non-human trajectories (the IROS 2017 N-expert; off in the paper), and in
// 3D-only mode the structure frames of movers the P-expert rejects as structure
// (HumanExpertOptions::structure_as_negatives).
//
// The product is taken as a sum of log-odds, the same number without overflow. Each P is first
// mapped by its detector's transformation (the paper gives non-probabilistic detectors 0.5, i.e.
// odds 1: no evidence either way) and then clamped into [1 − c, c] (c = 0.99: odds at most 99,
// where the original used odds 100 for P == 1 and nothing for P == 0, which gave 0·∞).
// Detections with no probability (negative after the transformation, e.g. 3D detections made
// before a classifier existed) do not enter the product.
//
// The defaults differ from the paper where measurement showed its rules teach the classifier
// furniture (README "The learning loop"): evidence is the mean log-odds per detector
// (EvidenceRule), the 3D-only mode keeps the motion test after iteration 0 (require_motion),
// static trajectories the classifier rejects become human-sized negatives (StaticExpertOptions),
// and each trajectory gives at most one sample a second, 30 in all (TrajectorySampling). Each is
// an option; the paper's behaviour is evidence kSum, require_motion false, static expert off,
// interval 0 and no bound, no height or structure test (HumanExpertOptions min_height_m and
// max_structure_share 0, which also keep every frame of a human trajectory as a positive) and
// positives_min_side_m 0 (with the paper's volume filter no cluster is thinner anyway),
// positives_off_static_map false and positives_min_thickness_m 0.
//
// Modes (`LabelMode`):
//  - k3dOnly: the 3D LiDAR alone. Iteration 0 (no 3D probabilities on the trajectory): a
//    trajectory is human iff it moves like a person (the P-expert, below). Once 3D detections
//    carry the classifier's probability: human iff P(Eq. 3) >= σ_t, or it moves like a person
//    and P >= motion_veto_probability (0.3, the melodic code's non-human threshold): the
//    classifier can then veto a walking-speed trolley that the P-expert alone lets through (the
//    paper's known weakness of motion-only labelling).
//  - k3dPlus2d, k3dPlusRgbd, kAll: the 3D detector plus the static detector(s) of the mode;
//    detections of detectors outside the mode are ignored. As in the authors' code a trajectory
//    must have been seen by at least min_static_detections static-detector detections; then at
//    iteration 0 it is human, afterwards human iff P(Eq. 3 over all the mode's detectors) >= σ_t.
//
// P-expert (IROS 2017; original-implementation.md §5), on the filtered track estimates stored
// with each associated detection: path length Σ‖Δp‖ >= 3.0 m, mean speed in [0.3, 1.0] m/s with
// the true speed ‖v‖ (the original averaged |vx + vy|), and at least min_in_range_fraction (0.5)
// of the detections with a speed in that range (a consistency test: a track that jumps once and
// stands still otherwise does not pass on its mean alone).
// N-expert: see StaticExpertOptions.
//
// Pure functions; thread-compatible.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/tracker.hpp"

namespace motl {

enum class LabelMode : std::uint8_t { k3dOnly, k3dPlus2d, k3dPlusRgbd, kAll };
const char* to_string(LabelMode mode);
// The detectors whose detections count in `mode`.
bool uses_detector(LabelMode mode, DetectorId detector);

enum class ProbabilityTransform : std::uint8_t {
  kIdentity,  // the detector's own P(human); a negative value means "none"
  kFixed,     // every detection gets fixed_probability (0.5 for detectors without a score)
};

struct DetectorProbabilityOptions {
  ProbabilityTransform transform = ProbabilityTransform::kIdentity;
  double fixed_probability = 0.5;
};

struct HumanExpertOptions {  // P-expert
  double min_path_m = 3.0;
  double min_speed_mps = 0.3;
  // The original's 1.0 m/s bounded |vx + vy|, not the speed: for a person walking at 1.4 m/s
  // that quantity ranges from 1.4 (along an axis) to 2.0 (diagonally) or 0 (the other diagonal).
  // With the true speed, 1.0 m/s rejects most ordinary walkers (1.0–1.6 m/s) and keeps the slow
  // machines; 1.8 m/s keeps walking and rejects running and vehicles.
  double max_speed_mps = 1.8;
  double min_in_range_fraction = 0.5;
  // The trajectory must also get somewhere: its filtered positions spread at least this far from
  // their mean. Path length and filtered speed alone let a standing object pass (its positions
  // jitter by centimetres a frame, which adds up to metres of "path" at ~0.3 m/s). 0 = the
  // paper's test.
  double min_extent_m = 1.0;
  // And it must be as tall as a walking adult where the 3D LiDAR can tell. In a frame whose
  // cluster top (box max z) was hit by beam k at horizontal range d from the sensor, the beam
  // above, k + 1, passes the object at z = h + d·tan(θ_k + Δθ); when that is below
  // min_height_m − height_margin_m, that beam would have hit a walking adult and did not: the
  // object is provably shorter. A trajectory with more than max_short_share of such frames, among
  // the frames where the test decides (a beam above the top exists), does not move like a
  // person: a trolley (~1 m) pushed or a ride-on scrubber (~1.35 m) driven at walking speed,
  // which the motion test alone lets through. Beyond ~15 m the beams are too far apart to
  // tell, so far frames rarely count as short. 0 = off (the paper's test). The beams and the
  // sensor's place are the VLP-16's on a level mount (sensor_*); frames whose box has no height
  // are not judged.
  double min_height_m = 1.5;
  double height_margin_m = 0.05;
  double max_short_share = 0.3;
  double sensor_x_m = 0.0;  // the 3D LiDAR in the robot frame
  double sensor_y_m = 0.0;
  double sensor_z_m = 0.8;
  double beam_min_deg = -15.0;  // the VLP-16: 16 beams, -15..+15 degrees, 2 degrees apart
  double beam_max_deg = 15.0;
  double beam_step_deg = 2.0;
  // And it must not be part of something that goes on up: in a frame whose cluster top was hit
  // by beam k, a return over its footprint from beam k + 1 (Cluster3d::above_gap_m within 1.5
  // beam steps at that range: the beams above the height filter) makes it a frame of structure.
  // A ceiling over a person is hit several beams higher, a wall right above its fragment. A
  // trajectory with more than max_structure_share of such 3D frames is a wall or pillar
  // fragment whose visible part slides as the robot moves (occlusion edges), not a person.
  // 0 = off.
  double max_structure_share = 0.2;
  // A mover the structure test rejects is shown to the learner as what it is: the clusters of
  // its frames that had structure right above them become negatives, paced like positives
  // (TrajectorySampling), decision kNotHuman. They are human-sized wall and pillar fragments the
  // volume filter passes, which the classifier would otherwise never see as negatives. Only the
  // frames that passed the test themselves count, so a person's frames on the same track are not
  // taken. Off by default: on five held-out scene pairs it changed the last iteration's AP by
  // -0.010 to +0.009 (README "The learning loop"). The height test's short frames are never
  // used so: measured on the atrium, a third of them were people, mostly sitters (a walking track
  // that took a sitter's cluster as it passed), and a sitter is as short as a trolley.
  // false: rejected movers give nothing.
  bool structure_as_negatives = false;
  // Positives come only from the frames of a human trajectory whose cluster reached adult
  // height (box top >= min_height_m - height_margin_m): a beam hit it there. A trolley or a
  // scrubber alone never does, nor a sitter's bench; a person does whenever the beams' spacing
  // at its range lets one hit its head or shoulders. In every mode: the static detectors'
  // trajectories take the same clusters (a sitter's legs with the bench, a pusher's with the
  // trolley). No effect when min_height_m is 0. false: every frame of a human trajectory.
  bool positives_reach_height = true;
  // Positives also leave out the frames of a human trajectory that had structure right above
  // the cluster (the test max_structure_share counts): a person passing under a shelf or beside
  // a wall, whose cluster there is partly wall, or a wall fragment on a person's track. In every
  // mode. No effect when max_structure_share is 0. false: keep them.
  bool positives_without_structure = true;
  // Positives also leave out the frames whose cluster is thinner than this on either horizontal
  // side: clusters the volume filter passes only through its thin side
  // (VolumeFilterOptions::min_thin_side_m), a person seen head on or a wall seen edge on.
  // They stay detections; only the learner does not take them as people. In every mode.
  // 0: keep them.
  double positives_min_side_m = 0.2;
  // Positives also leave out the frames whose cluster lay on the static map (Cluster3d::
  // on_static_structure): a wall fragment whose visible part slides as the robot moves. A
  // person is kept off the map (StaticMapOptions). In every mode. false: keep them.
  bool positives_off_static_map = true;
  // Positives also leave out the frames whose cluster is flat: its points lie within this of
  // their best-fit vertical plane, root mean square (horizontal_thickness_m). A wall fragment
  // beside the robot, whose top is where the highest beam met the wall (no beam above it to
  // show that it goes on up), is within the sensor's noise of one; of a person's frames, 0.3–0.7%
  // are (measured on the corridor and the atrium). In every mode. 0: keep them.
  double positives_min_thickness_m = 0.03;
  // Positives also leave out the frames whose cluster top the highest beam hit (beam_max_deg
  // at its range): there the field of view ends, not the object, so a wall beside the robot and
  // a person look alike, and no beam above can show either to go on up. With the VLP-16 at
  // 0.8 m, every frame of a 1.7 m person closer than 3.4 m. In every mode. No effect when
  // min_height_m is 0 (the beams' model off). Off by default: on nine held-out scene pairs it
  // took corridor training's wrong positive labels from 4.6–6.0% to 1.0–2.0%, but it costs a
  // person's close frames: the AP at equal iterations fell by up to 0.010 on average on the
  // atrium and the hall, with one iteration fewer on seven pairs (README "The learning loop").
  bool positives_below_top_beam = false;
};

// N-expert: a trajectory that stays in place. The IROS 2017 thresholds (path <= 0.2 m, mean
// speed <= 0.2 m/s) never fire on what the tracker reports: a standing object's filtered
// positions jitter by centimetres every frame, so the path grows with the track's length, and
// its filtered speeds are 0.25–0.32 m/s. So "in place" is measured by the extent of the filtered
// positions (largest distance from their mean) over a minimum duration, and the speed bound is
// set above that jitter.
struct StaticExpertOptions {
  bool enabled = true;
  double max_extent_m = 0.3;
  double max_speed_mps = 0.45;       // mean filtered speed
  double min_duration_s = 3.0;
  std::size_t min_detections = 10;   // 3D detections on the trajectory
  // A static trajectory becomes negatives only once the classifier scores it this low (mean
  // P over its 3D detections; none at iteration 0, when a sitter and a bench look alike to the
  // motion test), and, in the multisensor modes, only when no static detector saw it.
  double max_probability = 0.3;
};

// How Eq. 1-3 weigh a trajectory's detections.
enum class EvidenceRule : std::uint8_t {
  kSum,   // the paper: the product over every detection (a sum of log-odds), so a long static
          // trajectory scoring just above 0.5 per frame reaches P ~ 1 by its length alone
  kMean,  // per detector, the mean log-odds of its detections; summed over the detectors
};

// Which of a trajectory's clusters become samples (positives, static negatives).
struct TrajectorySampling {
  // At most one cluster per interval of the trajectory's time (the first at or after each
  // interval's start); 0 = every cluster (the paper). Consecutive clusters of one person are
  // nearly the same sample; spreading them in time makes a batch come from many trajectories.
  double interval_s = 1.0;
  // Then at most this many, evenly spread over the trajectory; 0 = no bound.
  std::size_t max_samples = 30;
};

struct LabelGeneratorOptions {
  LabelMode mode = LabelMode::k3dOnly;
  double sigma_t = 0.7;                  // Eq. 4 threshold
  double probability_clamp = 0.99;       // P into [1 − c, c] before the odds
  EvidenceRule evidence = EvidenceRule::kMean;
  double motion_veto_probability = 0.3;  // 3D-only, with a classifier: see above
  // 3D-only after iteration 0: a trajectory must still move like a person (and not be vetoed by
  // the classifier); false: the paper's rule, P >= sigma_t alone suffices (which lets static
  // furniture the classifier half-likes teach itself).
  bool require_motion = true;
  TrajectorySampling sampling;
  // Multisensor modes: the static detectors must have seen the trajectory at least this many
  // times (the authors' code: once) and for at least this share of its detections of the mode's
  // detectors. One stray leg detection on a trolley's track (its pusher's legs) would otherwise
  // make every cluster of the trolley a positive.
  std::size_t min_static_detections = 10;
  double min_static_share = 0.2;
  // 3D: identity (the SVM's probability); legs and upper body: fixed 0.5, as in the paper.
  std::array<DetectorProbabilityOptions, kDetectorCount> detectors{
      {{ProbabilityTransform::kIdentity, 0.5},
       {ProbabilityTransform::kFixed, 0.5},
       {ProbabilityTransform::kFixed, 0.5}}};
  HumanExpertOptions human;
  StaticExpertOptions static_expert;
};

// kHuman: positives; kStatic: the N-expert's negatives; kNotHuman: negatives from a mover the
// P-expert's height or structure test rejected; kRejected: no samples.
enum class TrajectoryDecision : std::uint8_t { kHuman, kStatic, kRejected, kNotHuman };
const char* to_string(TrajectoryDecision decision);

// Why the decision was taken, for logs and evaluation.
enum class DecisionReason : std::uint8_t {
  kMotion,             // P-expert (3D-only, iteration 0)
  kProbability,        // P(Eq. 3) >= σ_t
  kMotionNotVetoed,    // P-expert and P >= motion_veto_probability
  kStaticDetector,     // multisensor, iteration 0: seen by a static detector
  kStaticTrajectory,   // N-expert
  kVetoed,             // moved like a person but the classifier said no
  kNoStaticDetection,  // multisensor: never seen by a static detector
  kLowProbability,
  kNotHumanMotion,
  kTooShort,           // 3D-only: moved like a person but was provably shorter than one
  kStructure,          // 3D-only: moved like a person but had structure going on up over it
};
const char* to_string(DecisionReason reason);

struct TrajectoryMotion {
  double extent_m = 0.0;            // largest distance of a filtered position from their mean
  double path_length_m = 0.0;
  double mean_speed_mps = 0.0;
  double in_range_fraction = 0.0;   // of detections with speed in the P-expert's range
  double mean_variance_m2 = 0.0;    // mean var(x) + var(y)
  double duration_s = 0.0;
  // HumanExpertOptions::min_height_m: 3D frames the height test decides, and those of them in
  // which the object was provably shorter than a walking adult.
  std::size_t height_frames = 0;
  std::size_t short_frames = 0;
  // HumanExpertOptions::max_structure_share: 3D frames, and those with structure above.
  std::size_t lidar_frames = 0;
  std::size_t structure_frames = 0;
  double structure_share() const {
    return lidar_frames ? static_cast<double>(structure_frames) / static_cast<double>(lidar_frames) : 0.0;
  }
  double short_share() const { return height_frames ? static_cast<double>(short_frames) / static_cast<double>(height_frames) : 0.0; }
};

struct TrajectoryDiagnostics {
  std::uint64_t track_id = 0;
  TimeNs start_ns = 0;
  TimeNs end_ns = 0;
  TrajectoryDecision decision = TrajectoryDecision::kRejected;
  DecisionReason reason = DecisionReason::kNotHumanMotion;
  // P(Eq. 3) over the detections that carry a probability; NaN when none does.
  double probability = std::numeric_limits<double>::quiet_NaN();
  double log_odds = 0.0;
  std::size_t probabilities_used = 0;  // factors in the product
  std::array<std::size_t, kDetectorCount> detections{};  // per detector, in the mode
  TrajectoryMotion motion;
  std::size_t clusters = 0;  // distinct 3D clusters with features on the trajectory
  std::size_t samples = 0;   // after TrajectorySampling
  double mean_lidar_probability = std::numeric_limits<double>::quiet_NaN();  // of its 3D detections
};

struct TrajectoryLabels {
  std::vector<Sample> samples;  // one per distinct 3D cluster with features; empty if rejected
  TrajectoryDiagnostics diagnostics;
};

// The motion statistics of the P/N-experts over a track's history.
TrajectoryMotion trajectory_motion(const Track& track, const HumanExpertOptions& human);
// The height test of HumanExpertOptions for one 3D frame: 1 when the object was provably shorter
// than min_height_m, 0 when it may be as tall, -1 when the test cannot decide (no beam above its
// top, no box height, at the sensor, or the test is off).
int provably_short(const Box3& box, const Eigen::Vector2d& position_robot_m, const HumanExpertOptions& human);
// The structure test of HumanExpertOptions for one 3D frame: the lowest return over the
// cluster's footprint (`above_gap_m` over its top) came from the beam right above its top.
bool structure_above(const Box3& box, const Eigen::Vector2d& position_robot_m, float above_gap_m,
                     const HumanExpertOptions& human);
bool moves_like_person(const TrajectoryMotion& motion, const HumanExpertOptions& options);
bool is_static_trajectory(const TrajectoryMotion& motion, const StaticExpertOptions& options);
// The clusters `sampling` keeps of `clusters` (in history order, stamps non-decreasing).
std::vector<const TrackObservation*> sample_clusters(const std::vector<const TrackObservation*>& clusters,
                                                     const TrajectorySampling& sampling);

// Labels one finished trajectory (Tracker::take_finished()). Positives: label +1, source_id =
// track id; N-expert negatives: label −1, source_id = cluster id. Each sample's stamp is its
// detection's.
TrajectoryLabels label_trajectory(const Track& track, const LabelGeneratorOptions& options);

// A cluster that failed the volume filter (Cluster3d::human_sized == false) as a negative
// sample; the 3D detection thread can hand these straight to the learner.
Sample volume_filter_negative(const FeatureVector& features, TimeNs stamp_ns, std::uint64_t cluster_id);

}  // namespace motl
