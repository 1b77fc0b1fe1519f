#include "evaluation.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "cluster_truth.hpp"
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

}  // namespace

TestSet build_test_set(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                       const TestSetOptions& options) {
  std::size_t total = 0;
  {
    auto counter = open_recording(recording_dir);
    LabelledRevolution r;
    while (counter->next(r)) ++total;
  }
  if (total == 0) throw std::runtime_error(recording_dir + ": no revolutions");
  const std::size_t frames = std::min(options.frames, total);
  // Evenly spaced, centred in their slots: frame k is revolution floor((k + 0.5) · total / frames).
  std::vector<std::size_t> picks;
  for (std::size_t k = 0; k < frames; ++k) picks.push_back((2 * k + 1) * total / (2 * frames));

  TestSet test;
  daemon::Detection3dStage stage(detection);
  daemon::Detection3dOutput out;
  auto source = open_recording(recording_dir);
  LabelledRevolution r;
  std::size_t index = 0, next = 0;
  while (next < picks.size() && source->next(r)) {
    if (index++ != picks[next]) continue;
    const auto frame = static_cast<std::uint32_t>(next++);
    stage.process(r.revolution, nullptr, out);
    const std::vector<VisiblePerson> people = visible_people(r);
    std::map<std::uint32_t, bool> dont_care, clustered;
    for (const VisiblePerson& p : people) {
      const bool small = p.points < options.min_person_points;
      dont_care[p.object_id] = small;
      if (small) {
        ++test.dont_care_people;
      } else {
        ++test.people;
      }
    }
    for (const Cluster3d& c : stage.clusters()) {
      if (!c.human_sized) continue;
      const ClusterTruth truth = cluster_truth(r, c.point_indices, people);
      TestCluster t;
      t.features = c.features;
      t.frame = frame;
      t.range_m = c.centroid_m.head<2>().norm();
      if (truth.best_iou > options.iou_threshold) {
        t.person = truth.best_person;
        t.dont_care = dont_care[truth.best_person];
        if (!t.dont_care) clustered[truth.best_person] = true;
      }
      test.clusters.push_back(t);
    }
    test.people_clustered += clustered.size();
  }
  test.frames = next;
  return test;
}

Score score_model(const TestSet& test, const Model& model) {
  struct Scored {
    double score;
    std::size_t index;
  };
  std::vector<Scored> order;
  order.reserve(test.clusters.size());
  for (std::size_t i = 0; i < test.clusters.size(); ++i) {
    order.push_back({model.predict_probability(test.clusters[i].features), i});
  }
  std::stable_sort(order.begin(), order.end(), [](const Scored& a, const Scored& b) { return a.score > b.score; });
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> matched;  // (frame, person)
  std::vector<ScoredDetection> detections;
  for (const Scored& s : order) {
    const TestCluster& c = test.clusters[s.index];
    if (c.person != 0 && c.dont_care) continue;  // neither right nor wrong
    bool tp = false;
    if (c.person != 0) {
      bool& taken = matched[{c.frame, c.person}];
      tp = !taken;
      taken = true;
    }
    detections.push_back({s.score, tp});
  }
  Score score;
  score.curve = precision_recall_curve(std::move(detections), test.people);
  score.ap = average_precision(score.curve);
  return score;
}

Model train_offline_baseline(const std::string& recording_dir, const daemon::Detection3dStageOptions& detection,
                             const SvmOptions& svm, const BaselineOptions& options, std::size_t* positives_used,
                             std::size_t* negatives_used) {
  Reservoir positives(options.positives, options.seed);
  Reservoir negatives(options.negatives, options.seed ^ 0xFFFFULL);
  daemon::Detection3dStage stage(detection);
  daemon::Detection3dOutput out;
  auto source = open_recording(recording_dir);
  LabelledRevolution r;
  while (source->next(r)) {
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
        negatives.offer(s);
      }
    }
  }
  std::vector<Sample> samples = positives.samples();
  samples.insert(samples.end(), negatives.samples().begin(), negatives.samples().end());
  if (positives_used) *positives_used = positives.samples().size();
  if (negatives_used) *negatives_used = negatives.samples().size();
  return train_svm(samples, svm, 0);
}

}  // namespace motl::tools
