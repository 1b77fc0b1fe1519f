#pragma once
// The paper's evaluation protocol on simulated recordings (ARCHITECTURE.md "Evaluation"):
// average precision of the 3D human classifier on held-out frames of a different recording,
// for each iteration of online learning and for an offline classifier trained on ground truth.
//
// A test detection is a cluster that passes the volume filter, scored by the classifier. It is a
// true positive when its box overlaps a person's visible box (every point that hit the person,
// sensor frame) by IoU > 0.5 and that person was not matched by a higher-scored detection (VOC
// matching); people with fewer than min_person_points points are "don't care": detections on
// them are neither true nor false, and they are not counted as positives.
//
// Everything is also scored against each person's surviving box (the returns that pass the
// height filter, cluster_truth.hpp), where a person is counted when at least min_person_points
// of their returns survive. Clustering recall is broken down by posture, group and range band
// (TestPerson), and the segmentation's ceiling is reported: the share of counted people whose
// surviving points form a human-sized box, and the AP of a perfect classifier (score_perfect).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "annotations.hpp"
#include "labelled_revolutions.hpp"
#include "person_truth.hpp"
#include "motl/core/average_precision.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/daemon/perception_stages.hpp"

namespace motl::tools {

struct TestSetOptions {
  std::size_t frames = 100;               // revolutions, evenly spread over the recording
  std::uint32_t min_person_points = 10;   // fewer: don't care
  double iou_threshold = 0.5;
};

// Which of a person's boxes a cluster is matched against.
enum class TruthBox { kStrict, kSurviving };

struct TestCluster {
  FeatureVector features{};
  std::uint32_t frame = 0;
  std::uint32_t person = 0;  // the person it overlaps by IoU > threshold (0 = none)
  bool dont_care = false;    // it overlaps a don't-care person
  std::uint32_t person_surviving = 0;  // the same against the surviving boxes
  bool dont_care_surviving = false;
  float range_m = 0.0f;      // from the sensor, for near/far breakdowns
};

// Why a counted person has no cluster at IoU > threshold with their strict box, judged on the
// cluster that holds most of their surviving points (its "main cluster").
enum class Miss : std::uint8_t {
  kNone = 0,          // clustered
  kMergedPerson,      // the main cluster also holds another person (>= 20% of its points not theirs)
  kMergedStructure,   // ... furniture, walls, pillars or clutter
  kMergedMover,       // ... a trolley or the cleaning machine
  kSplit,             // the main cluster holds less than 70% of their surviving points
  kVolumeFilter,      // their own cluster, but not human-sized
  kBox,               // their own human-sized cluster, IoU <= threshold (e.g. the lowest 0.2 m missing)
  kNoCluster,         // none of their points is in a cluster (height filter, too few points)
};
inline constexpr std::size_t kMissKinds = 8;
const char* to_string(Miss miss);

// One person in one test frame (everyone with at least one return).
struct TestPerson {
  std::uint32_t frame = 0;
  std::uint32_t id = 0;
  bool truth_known = false;  // found in truth.jsonl; else posture and group are unknown
  sim::Activity activity = sim::Activity::kStanding;
  bool in_group = false;
  float range_m = 0.0f;      // horizontal, sensor to the centre of the strict box
  std::uint32_t points = 0;
  std::uint32_t surviving_points = 0;
  bool counted = false;             // points >= min_person_points
  bool counted_surviving = false;   // surviving_points >= min_person_points
  bool human_sized_surviving = false;  // the surviving points' box passes the volume filter
  bool clustered = false;           // a human-sized cluster has IoU > threshold with the strict box
  bool clustered_surviving = false;  // ... with the surviving box
  Miss miss = Miss::kNone;          // counted and not clustered: why
};

struct TestSet {
  std::vector<TestCluster> clusters;   // human-sized clusters of the test frames
  std::size_t frames = 0;
  std::size_t people = 0;              // counted people (positives), summed over frames
  std::size_t people_clustered = 0;    // of those, with a human-sized cluster at IoU > threshold
  std::size_t dont_care_people = 0;
  std::size_t people_surviving = 0;             // counted under the surviving box
  std::size_t people_clustered_surviving = 0;
  std::size_t people_human_sized = 0;  // counted (strict) people whose surviving box is human-sized
  std::vector<TestPerson> persons;
  double clustering_recall() const { return ratio(people_clustered, people); }
  double clustering_recall_surviving() const { return ratio(people_clustered_surviving, people_surviving); }
  // The segmentation's ceiling: the share of counted people that a perfect segmentation could
  // hand to the classifier at all.
  double human_sized_share() const { return ratio(people_human_sized, people); }
  static double ratio(std::size_t a, std::size_t b) {
    return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
  }
};

// Reads the test recording twice (to count, then to pick evenly spaced revolutions), and its
// truth.jsonl for posture and group. Every revolution goes through the 3D stage, with the
// recording's odometry (odom.csv), so that the test frames are segmented as motld would.
TestSet build_test_set(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                       const TestSetOptions& options);

// The revolutions build_test_set picks of `total`: `frames` evenly spread, centred in their slots.
std::vector<std::size_t> test_frame_picks(std::size_t total, std::size_t frames);

// A revolution is an annotated frame when it ends within this of the frame's stamp.
inline constexpr TimeNs kAnnotationToleranceNs = 50 * kNsPerMs;

// The test set of the revolutions `annotations` annotates (any recording: a real capture, an
// imported bag, a simulated one, whose own truth is then not used): each return is labelled with
// the annotated box it falls in, each box is a person whose strict box is the box as drawn and
// whose surviving box is that of its returns that pass the height filter; pedestrians with at
// least min_person_points returns are counted, groups and dont_care boxes are don't care.
// Posture and group are unknown. Throws std::runtime_error naming the annotation file and line
// for a frame no revolution ends near, or a box left a candidate.
TestSet build_annotated_test_set(const std::string& recording_dir, const Annotations& annotations,
                                 const daemon::Detection3dStageOptions& detection, const TestSetOptions& options);

// Annotations from a simulated recording's truth, of the revolutions build_test_set picks: every
// visible person's strict box (sensor frame), pedestrian with at least `min_person_points`
// returns, dont_care with fewer. What an annotator would draw; `motl eval --test-annotations` on
// it scores as the truth does.
Annotations truth_annotations(const std::string& recording_dir, std::size_t frames, std::uint32_t min_person_points);

// A frame to annotate: the revolution (sensor frame) and the pipeline's human-sized clusters as
// candidate boxes.
struct AnnotationDraft {
  Revolution revolution;
  AnnotatedFrame frame;
};
// `frames` revolutions of any recording, evenly spread as build_test_set picks them, each through
// the 3D stage with the recording's odometry; `each` is called per draft.
void draft_annotations(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                       std::size_t frames, const std::function<void(const AnnotationDraft&)>& each);

struct Score {
  double ap = 0.0;
  std::vector<PrPoint> curve;
};

// VOC matching of the test clusters scored by `model`, then all-point AP.
Score score_model(const TestSet& test, const Model& model, TruthBox box = TruthBox::kStrict);
// A perfect classifier on the pipeline's clusters: score 1 for a cluster matched to a person
// (IoU > threshold against `box`), 0 otherwise. Its AP is what segmentation leaves to learn.
Score score_perfect(const TestSet& test, TruthBox box);

// Clustering recall of one group of people (e.g. "posture" = "sitting").
struct RecallRow {
  std::string breakdown;  // posture, group, posture+group, range
  std::string value;      // e.g. sitting, in group, sitting in group, 5-10 m
  std::size_t people = 0, clustered = 0;                      // strict box
  std::size_t people_surviving = 0, clustered_surviving = 0;  // surviving box
  std::size_t human_sized = 0;  // of `people`, with a human-sized surviving box
  std::array<std::size_t, kMissKinds> misses{};  // of `people`, by Miss (index 0: clustered)
};
// By posture (walking, standing, sitting), group (alone, in group), both, and range band
// (0-5, 5-10, 10-15, >15 m). Groups with no people are left out.
std::vector<RecallRow> recall_breakdown(const TestSet& test);

// The model's probability for each of test.clusters, in their order.
std::vector<double> cluster_scores(const TestSet& test, const Model& model);

// How many counted people (strict box) a classifier finds at a score threshold, by the same rows
// as recall_breakdown: a person is found when a cluster matched to them (IoU > threshold) scores
// at least min_score. Its "all" row is the recall of the classifier's precision-recall curve at
// that score. Rows with nobody are left out.
struct ClassifierRecallRow {
  std::string breakdown;
  std::string value;
  std::size_t people = 0;     // counted
  std::size_t clustered = 0;  // of them, with a human-sized cluster matched to them
  std::size_t found = 0;      // of them, with such a cluster scoring >= min_score
};
std::vector<ClassifierRecallRow> classifier_recall_breakdown(const TestSet& test, const std::vector<double>& scores,
                                                             double min_score = 0.5);

struct BaselineOptions {
  std::size_t positives = 2100;  // ground-truth human clusters (human-sized, mostly person)
  std::size_t negatives = 2100;  // random non-human clusters
  std::uint64_t seed = 0x4241534CULL;
  bool any_negatives = true;     // also train the old baseline (negatives from every cluster)
};

struct Baseline {
  std::size_t positives = 0, negatives = 0;
  std::optional<Model> model;  // empty when not trained
};

struct Baselines {
  // Like for like: negatives are human-sized clusters whose points are mostly not a person, the
  // clutter the classifier has to reject at test time (test detections are human-sized clusters).
  Baseline human_sized;
  // The old baseline: negatives from every non-person cluster, mostly volume-filter failures
  // (walls, long furniture) that the classifier never sees at test time.
  Baseline any;
};

// Samples the baselines' training sets from every revolution of the training recording (the 3D
// stage fed with its odometry, as in motld) by reservoir sampling (deterministic) and trains
// them with `svm` (iteration 0). Positives, the same for both: human-sized clusters with at least
// half their points on one person. Clusters whose largest part is a person with less than half
// the points (merges) are neither.
Baselines train_offline_baselines(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                                  const SvmOptions& svm, const BaselineOptions& options);

}  // namespace motl::tools
