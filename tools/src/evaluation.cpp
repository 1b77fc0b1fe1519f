#include "evaluation.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <stdexcept>

#include "cluster_truth.hpp"
#include "offline_run.hpp"
#include "motl/core/splitmix64.hpp"
#include "motl/core/svm_training.hpp"

namespace motl::tools {

namespace {

// Algorithm R over a stream of samples.
class Reservoir {
 public:
  Reservoir(std::size_t capacity, std::uint64_t seed) : capacity_(capacity), state_(seed) {}
  void offer(const Sample& s) {
    ++seen_;
    if (samples_.size() < capacity_) {
      samples_.push_back(s);
      return;
    }
    const std::uint64_t j = splitmix64(state_) % seen_;
    if (j < capacity_) samples_[static_cast<std::size_t>(j)] = s;
  }
  const std::vector<Sample>& samples() const { return samples_; }

 private:
  std::size_t capacity_;
  std::uint64_t state_;
  std::uint64_t seen_ = 0;
  std::vector<Sample> samples_;
};

// The recording's odometry (odom.csv, if any) handed to the stage up to each revolution, a little
// beyond its end as run_recording() does (the pose is interpolated at the last firing).
class OdometryFeed {
 public:
  explicit OdometryFeed(const std::string& recording_dir)
      : odometry_(read_odometry_csv(std::filesystem::path(recording_dir) / "odom.csv")) {}
  void feed_until(TimeNs end_ns, daemon::Detection3dStage& stage) {
    while (next_ < odometry_.size() && odometry_[next_].stamp_ns <= end_ns + 50 * kNsPerMs) {
      stage.add_odometry(odometry_[next_++]);
    }
  }

 private:
  std::vector<Odometry> odometry_;
  std::size_t next_ = 0;
};

// The Miss of a counted person who has no matching cluster. `cluster_of` maps each point of the
// revolution to its cluster (-1: none).
Miss classify_miss(const LabelledRevolution& r, const std::vector<Cluster3d>& clusters,
                   const std::vector<int>& cluster_of, const FilteredCloud& filtered, std::uint32_t person,
                   std::uint32_t surviving_points) {
  std::map<int, std::uint32_t> in_cluster;  // cluster -> this person's points in it
  for (const std::uint32_t i : filtered.index) {
    if (r.object_id[i] == person && r.object_class[i] == sim::ObjectClass::kPerson && cluster_of[i] >= 0) {
      ++in_cluster[cluster_of[i]];
    }
  }
  if (in_cluster.empty()) return Miss::kNoCluster;
  int main_cluster = -1;
  std::uint32_t own = 0;
  for (const auto& [c, n] : in_cluster) {
    if (n > own) {
      own = n;
      main_cluster = c;
    }
  }
  const Cluster3d& c = clusters[static_cast<std::size_t>(main_cluster)];
  std::uint32_t other_person = 0, structure = 0, mover = 0;
  for (const std::uint32_t i : c.point_indices) {
    if (r.object_id[i] == person) continue;
    switch (r.object_class[i]) {
      case sim::ObjectClass::kPerson: ++other_person; break;
      case sim::ObjectClass::kTrolley:
      case sim::ObjectClass::kCleaningMachine: ++mover; break;
      default: ++structure; break;
    }
  }
  const std::uint32_t foreign = other_person + structure + mover;
  if (foreign >= 5 && 5 * foreign >= c.point_indices.size()) {
    if (other_person >= structure && other_person >= mover) return Miss::kMergedPerson;
    return mover >= structure ? Miss::kMergedMover : Miss::kMergedStructure;
  }
  if (10 * own < 7 * surviving_points) return Miss::kSplit;
  if (!c.human_sized) return Miss::kVolumeFilter;
  return Miss::kBox;
}

}  // namespace

const char* to_string(Miss miss) {
  switch (miss) {
    case Miss::kNone: return "clustered";
    case Miss::kMergedPerson: return "merged_person";
    case Miss::kMergedStructure: return "merged_structure";
    case Miss::kMergedMover: return "merged_mover";
    case Miss::kSplit: return "split";
    case Miss::kVolumeFilter: return "volume_filter";
    case Miss::kBox: return "box";
    case Miss::kNoCluster: return "no_cluster";
  }
  return "?";
}

namespace {

std::size_t count_revolutions(const std::string& recording_dir, bool require_hits) {
  std::size_t total = 0;
  auto counter = open_recording(recording_dir, require_hits);
  LabelledRevolution r;
  while (counter->next(r)) ++total;
  if (total == 0) throw std::runtime_error(recording_dir + ": no revolutions");
  return total;
}

// Every revolution of a recording through the 3D stage with the recording's odometry, as in
// motld, so that a segmentation with memory (the static map) has the same history at any frame
// the caller looks at: each(index, revolution, stage) after the stage took the revolution; false
// stops.
template <typename Each>
void for_each_staged_revolution(const std::string& recording_dir, bool require_hits,
                                const daemon::Detection3dStageOptions& detection, Each&& each) {
  daemon::Detection3dStage stage(detection);
  daemon::Detection3dOutput out;
  OdometryFeed odometry(recording_dir);
  auto source = open_recording(recording_dir, require_hits);
  LabelledRevolution r;
  for (std::size_t index = 0; source->next(r); ++index) {
    odometry.feed_until(r.revolution.end_ns, stage);
    stage.process(r.revolution, nullptr, out);
    if (!each(index, r, stage)) return;
  }
}

// An annotator's box has a size: a person or cluster seen as one point gets 1 mm.
Box3 with_size(Box3 box) {
  box.max_m = box.max_m.cwiseMax(box.min_m + Eigen::Vector3f::Constant(1e-3f));
  return box;
}

// An annotated person of a test frame (build_annotated_test_set): the box as drawn, sensor frame.
struct AnnotatedPerson {
  Box3 box;
  bool counted_category = true;  // pedestrian; group and dont_care are never positives
};

// One test frame: the people of the labelled revolution `r` (every object of class person with a
// return) and the human-sized clusters the stage made of it. `truth` gives posture and group
// (simulated recordings); `annotated` replaces each person's strict box with the annotated one.
void add_test_frame(TestSet& test, const LabelledRevolution& r, const daemon::Detection3dStage& stage,
                    const daemon::Detection3dStageOptions& detection, const TestSetOptions& options,
                    const PersonTruth* truth, const std::map<std::uint32_t, AnnotatedPerson>* annotated,
                    FilteredCloud& filtered) {
  const auto frame = static_cast<std::uint32_t>(test.frames++);
  // The height filter's survivors, as the stage's own Detector3d computes them.
  filter_height(r.revolution, effective_height_filter(detection.detection), filtered);
  const VolumeFilterOptions volume = effective_volume_filter(detection.detection);
  std::vector<VisiblePerson> people;
  if (annotated == nullptr) {
    people = visible_people(r, filtered, volume);
  } else {
    std::vector<std::pair<std::uint32_t, Box3>> boxes;
    for (const auto& [id, person] : *annotated) boxes.emplace_back(id, person.box);
    people = boxed_people(r.revolution, filtered, volume, boxes);
  }
  const TimeNs mid_ns = r.revolution.start_ns + (r.revolution.end_ns - r.revolution.start_ns) / 2;
  const std::size_t first_person = test.persons.size();
  std::map<std::uint32_t, std::size_t> person_index;  // id -> test.persons
  for (const VisiblePerson& p : people) {
    TestPerson t;
    t.frame = frame;
    t.id = p.object_id;
    PersonState state;
    t.truth_known = truth != nullptr && truth->find(mid_ns, p.object_id, state);
    t.activity = state.activity;
    t.in_group = state.in_group;
    t.range_m = (0.5f * (p.box.min_m + p.box.max_m)).head<2>().norm();
    t.points = p.points;
    t.surviving_points = p.surviving_points;
    const bool category = annotated == nullptr || annotated->at(p.object_id).counted_category;
    t.counted = category && p.points >= options.min_person_points;
    t.counted_surviving = category && p.surviving_points >= options.min_person_points;
    t.human_sized_surviving = p.surviving_human_sized;
    if (t.counted) {
      ++test.people;
      if (t.human_sized_surviving) ++test.people_human_sized;
    } else {
      ++test.dont_care_people;
    }
    if (t.counted_surviving) ++test.people_surviving;
    person_index[p.object_id] = test.persons.size();
    test.persons.push_back(t);
  }
  for (const Cluster3d& c : stage.clusters()) {
    if (!c.human_sized) continue;
    const ClusterTruth ct = cluster_truth(r, c.point_indices, people);
    TestCluster t;
    t.features = c.features;
    t.frame = frame;
    t.range_m = c.centroid_m.head<2>().norm();
    if (ct.best_iou > options.iou_threshold) {
      TestPerson& p = test.persons[person_index.at(ct.best_person)];
      t.person = ct.best_person;
      t.dont_care = !p.counted;
      if (p.counted) p.clustered = true;
    }
    if (ct.best_iou_surviving > options.iou_threshold) {
      TestPerson& p = test.persons[person_index.at(ct.best_person_surviving)];
      t.person_surviving = ct.best_person_surviving;
      t.dont_care_surviving = !p.counted_surviving;
      if (p.counted_surviving) p.clustered_surviving = true;
    }
    test.clusters.push_back(t);
  }
  const std::vector<Cluster3d>& clusters = stage.clusters();
  std::vector<int> cluster_of(r.revolution.points.size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    for (const std::uint32_t i : clusters[c].point_indices) cluster_of[i] = static_cast<int>(c);
  }
  for (std::size_t k = first_person; k < test.persons.size(); ++k) {
    TestPerson& p = test.persons[k];
    test.people_clustered += p.clustered;
    test.people_clustered_surviving += p.clustered_surviving;
    if (p.counted && !p.clustered) p.miss = classify_miss(r, clusters, cluster_of, filtered, p.id, p.surviving_points);
  }
}

}  // namespace

TestSet build_test_set(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                       const TestSetOptions& options) {
  const std::vector<std::size_t> picks = test_frame_picks(count_revolutions(recording_dir, true), options.frames);
  const PersonTruth truth = PersonTruth::read(recording_dir);
  TestSet test;
  FilteredCloud filtered;
  std::size_t next = 0;
  for_each_staged_revolution(recording_dir, true, detection,
                             [&](std::size_t index, const LabelledRevolution& r, const daemon::Detection3dStage& stage) {
                               if (index != picks[next]) return true;
                               add_test_frame(test, r, stage, detection, options, &truth, nullptr, filtered);
                               return ++next < picks.size();
                             });
  return test;
}

std::vector<std::size_t> test_frame_picks(std::size_t total, std::size_t frames) {
  frames = std::min(frames, total);
  // Evenly spaced, centred in their slots: frame k is revolution floor((k + 0.5) · total / frames).
  std::vector<std::size_t> picks;
  for (std::size_t k = 0; k < frames; ++k) picks.push_back((2 * k + 1) * total / (2 * frames));
  return picks;
}

Annotations truth_annotations(const std::string& recording_dir, std::size_t frames, std::uint32_t min_person_points) {
  const std::vector<std::size_t> picks = test_frame_picks(count_revolutions(recording_dir, true), frames);
  Annotations a;
  auto source = open_recording(recording_dir);
  LabelledRevolution r;
  std::size_t index = 0, next = 0;
  while (next < picks.size() && source->next(r)) {
    if (index++ != picks[next]) continue;
    ++next;
    AnnotatedFrame f;
    f.stamp_ns = r.revolution.end_ns;
    for (const VisiblePerson& p : visible_people(r)) {
      AnnotatedBox box;
      box.category = p.points >= min_person_points ? AnnotationCategory::kPedestrian : AnnotationCategory::kDontCare;
      box.box = with_size(p.box);
      f.boxes.push_back(box);
    }
    a.frames.push_back(std::move(f));
  }
  return a;
}

void draft_annotations(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                       std::size_t frames, const std::function<void(const AnnotationDraft&)>& each) {
  const std::vector<std::size_t> picks = test_frame_picks(count_revolutions(recording_dir, false), frames);
  AnnotationDraft draft;
  std::size_t next = 0;
  for_each_staged_revolution(recording_dir, false, detection,
                             [&](std::size_t index, const LabelledRevolution& r, const daemon::Detection3dStage& stage) {
                               if (index != picks[next]) return true;
                               draft.frame = AnnotatedFrame{};
                               draft.frame.stamp_ns = r.revolution.end_ns;
                               for (const Cluster3d& c : stage.clusters()) {
                                 if (!c.human_sized) continue;
                                 AnnotatedBox box;
                                 box.category = AnnotationCategory::kCandidate;
                                 box.box = with_size(points_box(r.revolution, c.point_indices));
                                 draft.frame.boxes.push_back(box);
                               }
                               draft.revolution = r.revolution;
                               each(draft);
                               return ++next < picks.size();
                             });
}

TestSet build_annotated_test_set(const std::string& recording_dir, const Annotations& annotations,
                                 const daemon::Detection3dStageOptions& detection, const TestSetOptions& options) {
  TestSet test;
  FilteredCloud filtered;
  LabelledRevolution r;
  std::vector<bool> used(annotations.frames.size(), false);
  std::map<std::uint32_t, AnnotatedPerson> annotated;
  const Eigen::Isometry3f& mount = detection.detection.height.sensor_to_robot;
  for_each_staged_revolution(recording_dir, false, detection, [&](std::size_t, const LabelledRevolution& staged,
                                                                  const daemon::Detection3dStage& stage) {
    const AnnotatedFrame* f = find_frame(annotations, staged.revolution.end_ns, kAnnotationToleranceNs);
    if (f == nullptr || used[static_cast<std::size_t>(f - annotations.frames.data())]) return true;
    r = staged;  // relabelled below from the boxes
    used[static_cast<std::size_t>(f - annotations.frames.data())] = true;
    // Every return labelled with the annotated box it falls in (the smallest, where boxes
    // overlap), as if the annotator's boxes were the simulator's people.
    std::vector<Box3> boxes;
    annotated.clear();
    for (std::size_t b = 0; b < f->boxes.size(); ++b) {
      const AnnotatedBox& box = f->boxes[b];
      if (box.category == AnnotationCategory::kCandidate)
        throw std::runtime_error(annotations.path + ":" + std::to_string(f->line) + ": box " + std::to_string(b) +
                                 " is still a candidate (set its category: pedestrian, group or dont_care)");
      boxes.push_back(sensor_box(*f, box, mount));
      annotated[static_cast<std::uint32_t>(b + 1)] = {boxes.back(), box.category == AnnotationCategory::kPedestrian};
    }
    const std::size_t n = r.revolution.points.size();
    r.object_id.assign(n, sim::kNoObject);
    r.object_class.assign(n, sim::ObjectClass::kNone);
    for (std::size_t i = 0; i < n; ++i) {
      float smallest = std::numeric_limits<float>::max();
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (!contains(boxes[b], r.revolution.points[i])) continue;
        const float volume = boxes[b].size_m().prod();
        if (volume >= smallest) continue;
        smallest = volume;
        r.object_id[i] = static_cast<std::uint32_t>(b + 1);
        r.object_class[i] = sim::ObjectClass::kPerson;
      }
    }
    add_test_frame(test, r, stage, detection, options, nullptr, &annotated, filtered);
    return true;
  });
  for (std::size_t k = 0; k < used.size(); ++k) {
    if (!used[k])
      throw std::runtime_error(annotations.path + ":" + std::to_string(annotations.frames[k].line) +
                               ": no revolution of " + recording_dir + " ends within 50 ms of stamp_ns " +
                               std::to_string(annotations.frames[k].stamp_ns));
  }
  return test;
}

namespace {

// VOC matching in descending score order, then all-point AP.
Score score_clusters(const TestSet& test, const std::vector<double>& scores, TruthBox box) {
  const bool strict = box == TruthBox::kStrict;
  std::vector<std::size_t> order(test.clusters.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> matched;  // (frame, person)
  std::vector<ScoredDetection> detections;
  for (const std::size_t i : order) {
    const TestCluster& c = test.clusters[i];
    const std::uint32_t person = strict ? c.person : c.person_surviving;
    const bool dont_care = strict ? c.dont_care : c.dont_care_surviving;
    if (person != 0 && dont_care) continue;  // neither right nor wrong
    bool tp = false;
    if (person != 0) {
      bool& taken = matched[{c.frame, person}];
      tp = !taken;
      taken = true;
    }
    detections.push_back({scores[i], tp});
  }
  Score score;
  score.curve = precision_recall_curve(std::move(detections), strict ? test.people : test.people_surviving);
  score.ap = average_precision(score.curve);
  return score;
}

}  // namespace

Score score_model(const TestSet& test, const Model& model, TruthBox box) {
  return score_clusters(test, cluster_scores(test, model), box);
}

Score score_perfect(const TestSet& test, TruthBox box) {
  std::vector<double> scores;
  scores.reserve(test.clusters.size());
  for (const TestCluster& c : test.clusters) {
    scores.push_back((box == TruthBox::kStrict ? c.person : c.person_surviving) != 0 ? 1.0 : 0.0);
  }
  return score_clusters(test, scores, box);
}

namespace {

using BreakdownKey = std::pair<std::string, std::string>;  // (breakdown, value)

// Every row of the breakdowns, in a fixed order whatever the data.
std::vector<BreakdownKey> breakdown_keys() {
  const char* postures[] = {"walking", "standing", "sitting"};
  std::vector<BreakdownKey> keys = {{"all", "all"}};
  for (const char* p : postures) keys.emplace_back("posture", p);
  keys.emplace_back("posture", "unknown");
  for (const char* g : {"alone", "in group", "unknown"}) keys.emplace_back("group", g);
  for (const char* p : postures) {
    keys.emplace_back("posture+group", std::string(p) + " alone");
    keys.emplace_back("posture+group", std::string(p) + " in group");
  }
  for (const char* b : {"0-5 m", "5-10 m", "10-15 m", ">15 m"}) keys.emplace_back("range", b);
  keys.emplace_back("posture+group", "unknown");  // last, where the tables have always had it
  return keys;
}

// The rows one person counts in: all, posture, group, both, range band.
std::array<BreakdownKey, 5> keys_of(const TestPerson& p) {
  const char* postures[] = {"walking", "standing", "sitting"};
  const std::string posture = p.truth_known ? postures[static_cast<int>(p.activity)] : "unknown";
  const std::string group = !p.truth_known ? "unknown" : p.in_group ? "in group" : "alone";
  const std::string band = p.range_m < 5.0f    ? "0-5 m"
                           : p.range_m < 10.0f ? "5-10 m"
                           : p.range_m < 15.0f ? "10-15 m"
                                               : ">15 m";
  return {BreakdownKey{"all", "all"}, BreakdownKey{"posture", posture}, BreakdownKey{"group", group},
          BreakdownKey{"posture+group", p.truth_known ? posture + " " + group : "unknown"},
          BreakdownKey{"range", band}};
}

// One row per key, in breakdown_keys()'s order; `add` fills a person's rows.
template <typename Row, typename Add>
std::vector<Row> breakdown(const TestSet& test, Add add) {
  std::vector<Row> rows;
  std::map<BreakdownKey, std::size_t> index;
  for (const BreakdownKey& k : breakdown_keys()) {
    index[k] = rows.size();
    rows.push_back(Row{});
    rows.back().breakdown = k.first;
    rows.back().value = k.second;
  }
  for (std::size_t i = 0; i < test.persons.size(); ++i) {
    for (const BreakdownKey& k : keys_of(test.persons[i])) add(rows[index.at(k)], i);
  }
  return rows;
}

}  // namespace

std::vector<RecallRow> recall_breakdown(const TestSet& test) {
  std::vector<RecallRow> rows = breakdown<RecallRow>(test, [&](RecallRow& r, std::size_t i) {
    const TestPerson& p = test.persons[i];
    if (p.counted) {
      ++r.people;
      r.clustered += p.clustered;
      r.human_sized += p.human_sized_surviving;
      ++r.misses[static_cast<std::size_t>(p.miss)];
    }
    if (p.counted_surviving) {
      ++r.people_surviving;
      r.clustered_surviving += p.clustered_surviving;
    }
  });
  rows.erase(std::remove_if(rows.begin(), rows.end(),
                            [](const RecallRow& r) { return r.people == 0 && r.people_surviving == 0; }),
             rows.end());
  return rows;
}

std::vector<double> cluster_scores(const TestSet& test, const Model& model) {
  std::vector<double> scores;
  scores.reserve(test.clusters.size());
  for (const TestCluster& c : test.clusters) scores.push_back(model.predict_probability(c.features));
  return scores;
}

std::vector<ClassifierRecallRow> classifier_recall_breakdown(const TestSet& test, const std::vector<double>& scores,
                                                             double min_score) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> found;  // (frame, person)
  for (std::size_t i = 0; i < test.clusters.size() && i < scores.size(); ++i) {
    const TestCluster& c = test.clusters[i];
    if (c.person != 0 && scores[i] >= min_score) found.insert({c.frame, c.person});
  }
  std::vector<ClassifierRecallRow> rows =
      breakdown<ClassifierRecallRow>(test, [&](ClassifierRecallRow& r, std::size_t i) {
        const TestPerson& p = test.persons[i];
        if (!p.counted) return;
        ++r.people;
        r.clustered += p.clustered;
        r.found += found.count({p.frame, p.id});
      });
  rows.erase(std::remove_if(rows.begin(), rows.end(), [](const ClassifierRecallRow& r) { return r.people == 0; }),
             rows.end());
  return rows;
}

Baselines train_offline_baselines(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                                  const SvmOptions& svm, const BaselineOptions& options) {
  Reservoir positives(options.positives, options.seed);
  Reservoir any_negatives(options.negatives, options.seed ^ 0xFFFFULL);
  Reservoir human_sized_negatives(options.negatives, options.seed ^ 0xFF00FFULL);
  daemon::Detection3dStage stage(detection);
  daemon::Detection3dOutput out;
  OdometryFeed odometry(recording_dir);
  auto source = open_recording(recording_dir);
  LabelledRevolution r;
  while (source->next(r)) {
    odometry.feed_until(r.revolution.end_ns, stage);
    stage.process(r.revolution, nullptr, out);
    const std::vector<VisiblePerson> people = visible_people(r);
    for (const Cluster3d& c : stage.clusters()) {
      const ClusterTruth truth = cluster_truth(r, c.point_indices, people);
      Sample s;
      s.features = c.features;
      s.stamp_ns = r.revolution.end_ns;
      if (truth.majority_class == sim::ObjectClass::kPerson) {
        if (!c.human_sized || truth.majority_fraction < 0.5) continue;  // mixed or merged: not a clean label
        s.label = 1;
        positives.offer(s);
      } else {
        s.label = -1;
        if (options.any_negatives) any_negatives.offer(s);
        if (c.human_sized) human_sized_negatives.offer(s);
      }
    }
  }
  auto train = [&](const Reservoir& negatives) {
    Baseline b;
    std::vector<Sample> samples = positives.samples();
    samples.insert(samples.end(), negatives.samples().begin(), negatives.samples().end());
    b.positives = positives.samples().size();
    b.negatives = negatives.samples().size();
    b.model.emplace(train_svm(samples, svm, 0));
    return b;
  };
  Baselines baselines;
  baselines.human_sized = train(human_sized_negatives);
  if (options.any_negatives) baselines.any = train(any_negatives);
  return baselines;
}

}  // namespace motl::tools
