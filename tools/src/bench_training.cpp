// `motl bench training`: SVM training time per Batch Incremental Training iteration for growing
// training sets (600, 1,200, ..., 4,200 samples: 300 + 300 per iteration, the paper's 7
// iterations), with the paper code's parameters (C = 8, gamma = 0.02, probability outputs);
// prediction time per cluster with each model, idle and while another training runs; and
// whether two trainings on the same samples give byte-identical model files.
//
// Input: the 61-D features of Detector3d's clusters on `--seconds` of the rendered scene,
// labelled by ground truth (+1 when most of a cluster's points hit a person); when that gives
// fewer than 300 of either class, synthetic two-class features shaped like cluster features
// (per-feature scales from 0.01 to hundreds; the classes differ in a third of the features,
// overlapping). The output says which.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "bench.hpp"
#include "bench_util.hpp"
#include "scene_mount.hpp"
#include "labelled_revolutions.hpp"
#include "motl/core/detector3d.hpp"
#include "motl/sim/scene.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/core/svm_training.hpp"

namespace motl::tools {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

// Deterministic normal variates (std::normal_distribution is not specified across libraries).
double gaussian(std::mt19937_64& rng) {
  constexpr double kTwoPi = 6.283185307179586;
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

std::vector<Sample> synthetic_samples(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Sample> samples(count);
  for (std::size_t i = 0; i < count; ++i) {
    Sample& s = samples[i];
    s.label = i % 2 == 0 ? 1 : -1;
    for (std::size_t j = 0; j < kFeatureCount; ++j) {
      const double scale = std::pow(10.0, static_cast<double>(j % 5) - 2.0) * (j == 0 ? 300.0 : 1.0);
      const double shift = (j % 3 == 0) ? 0.25 * static_cast<double>(s.label) : 0.0;
      s.features[j] = static_cast<float>(scale * (2.0 + shift + gaussian(rng)));
    }
  }
  return samples;
}

// Ground-truth-labelled cluster features from the rendered scene; alternating +1/-1 so any
// prefix is balanced. Empty on failure.
std::vector<Sample> scene_samples(const BenchOptions& options, std::string& note) {
  std::vector<Sample> positives, negatives;
  try {
    Detection3dOptions detection;
    detection.height.sensor_to_robot = scene_mount(options.scene);
    Detector3d detector(detection);
    auto source = render_scene(options.scene, options.seed, options.seconds);
    LabelledRevolution labelled;
    while (source->next(labelled)) {
      for (const Cluster3d& c : detector.detect(labelled.revolution)) {
        std::size_t person = 0;
        for (std::uint32_t i : c.point_indices) person += labelled.object_class[i] == sim::ObjectClass::kPerson ? 1U : 0U;
        Sample s;
        s.features = c.features;
        s.label = 2 * person > c.point_indices.size() ? 1 : -1;
        if (all_finite(s.features)) (s.label == 1 ? positives : negatives).push_back(s);
      }
    }
  } catch (const std::exception& e) {
    note = e.what();
    return {};
  }
  note = std::to_string(positives.size()) + " person and " + std::to_string(negatives.size()) + " other clusters";
  std::vector<Sample> out;
  for (std::size_t i = 0; i < std::min(positives.size(), negatives.size()); ++i) {
    out.push_back(positives[i]);
    out.push_back(negatives[i]);
  }
  return out;
}

double predict_us(const Model& model, const std::vector<Sample>& queries) {
  const auto start = Clock::now();
  double sink = 0.0;
  for (const Sample& q : queries) sink += model.predict_probability(q.features);
  const double us = seconds_since(start) * 1e6 / static_cast<double>(queries.size());
  return sink < -1.0 ? -us : us;  // keeps `sink` alive
}

}  // namespace

int bench_training(const BenchOptions& options) {
  const int repetitions = std::max(1, options.repetitions);
  SvmOptions svm;  // the paper code's defaults
  std::printf("motl bench training: libsvm C-SVC RBF, C=%g gamma=%g probability=1 shrinking=%d, %d repetition(s), medians\n",
              svm.c, svm.gamma, svm.shrinking ? 1 : 0, repetitions);
  std::string note;
  std::vector<Sample> all = scene_samples(options, note);
  std::vector<Sample> queries;
  if (all.size() >= 1200) {
    std::printf("input: Detector3d clusters of %.0f s of %s (seed %llu), ground-truth labels: %s\n", options.seconds,
                options.scene.c_str(), static_cast<unsigned long long>(options.seed), note.c_str());
    // Every 5th balanced pair is held out for prediction timing and accuracy.
    std::vector<Sample> train;
    for (std::size_t i = 0; i + 1 < all.size(); i += 2) {
      std::vector<Sample>& to = (i / 2) % 5 == 4 ? queries : train;
      to.push_back(all[i]);
      to.push_back(all[i + 1]);
    }
    all = std::move(train);
  } else {
    std::printf("input: SYNTHETIC 2-class 61-D features resembling cluster features (seed %llu): the scene gave %s\n",
                static_cast<unsigned long long>(options.seed), note.c_str());
    all = synthetic_samples(4200, options.seed);
    queries = synthetic_samples(2000, options.seed + 1);
  }
  std::printf("%5s %9s %10s %5s %12s %16s %10s %10s\n", "iter", "samples", "train_s", "nSV", "predict_us",
              "predict_busy_us", "accuracy", "identical");
  int failures = 0;
  for (std::size_t n = 600, iteration = 1; n <= std::min<std::size_t>(4200, all.size()); n += 600, ++iteration) {
    const std::vector<Sample> train(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n));
    std::vector<double> times;
    std::vector<std::uint8_t> first_bytes;
    bool identical = true;
    std::unique_ptr<Model> model;
    for (int r = 0; r < repetitions; ++r) {
      const auto start = Clock::now();
      Model m = train_svm(train, svm, static_cast<std::uint32_t>(iteration));
      times.push_back(seconds_since(start));
      std::vector<std::uint8_t> bytes = serialize(m);
      if (r == 0) {
        first_bytes = std::move(bytes);
      } else {
        identical = identical && bytes == first_bytes;
      }
      model = std::make_unique<Model>(std::move(m));
    }
    if (repetitions < 2) identical = serialize(train_svm(train, svm, static_cast<std::uint32_t>(iteration))) == first_bytes;
    failures += identical ? 0 : 1;
    std::vector<double> idle, busy;
    for (int r = 0; r < repetitions; ++r) idle.push_back(predict_us(*model, queries));
    {
      // Prediction while another training runs on the other core(s): the learner thread's
      // effect on detection, without SCHED_IDLE (worst case).
      std::thread trainer([&train, &svm] { (void)train_svm(train, svm, 0); });
      for (int r = 0; r < repetitions; ++r) busy.push_back(predict_us(*model, queries));
      trainer.join();
    }
    std::size_t correct = 0;
    for (const Sample& q : queries) correct += (model->predict_probability(q.features) > 0.5) == (q.label == 1) ? 1U : 0U;
    std::printf("%5zu %9zu %10.3f %5zu %12.1f %16.1f %10.3f %10s\n", iteration, n, median(times),
                model->support_vector_count(), median(idle), median(busy),
                static_cast<double>(correct) / static_cast<double>(queries.size()), identical ? "yes" : "NO");
    std::fflush(stdout);
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace motl::tools
