// `motl bench pipeline`: the 3D pipeline per revolution as motld's detection thread runs it
// (height filter, adaptive clustering, boxes, features, SVM classification of the human-sized
// clusters with a trained model), median and p99 on one core; then the same while a training
// of 4,200 samples runs in another thread, to show that training does not move detection.

#include <atomic>
#include <cstdio>
#include <exception>
#include <thread>
#include <vector>

#include "bench.hpp"
#include "bench_util.hpp"
#include "cluster_truth.hpp"
#include "labelled_revolutions.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/daemon/perception_stages.hpp"
#include "scene_mount.hpp"

namespace motl::tools {

namespace {

// Ground-truth-labelled samples of the revolutions' clusters, alternating classes (balanced prefix).
std::vector<Sample> labelled_samples(const std::vector<LabelledRevolution>& revolutions,
                                     const daemon::Detection3dStageOptions& options) {
  std::vector<Sample> positives, negatives;
  daemon::Detection3dStage stage(options);
  daemon::Detection3dOutput out;
  for (const LabelledRevolution& r : revolutions) {
    stage.process(r.revolution, nullptr, out);
    const auto people = visible_people(r);
    for (const Cluster3d& c : stage.clusters()) {
      Sample s;
      s.features = c.features;
      s.label = cluster_truth(r, c.point_indices, people).majority_class == sim::ObjectClass::kPerson ? 1 : -1;
      (s.label > 0 ? positives : negatives).push_back(s);
    }
  }
  std::vector<Sample> mixed;
  for (std::size_t i = 0; i < std::min(positives.size(), negatives.size()); ++i) {
    mixed.push_back(positives[i]);
    mixed.push_back(negatives[i]);
  }
  return mixed;
}

struct Timing {
  std::vector<double> ms;
  std::size_t detections = 0;
};

Timing time_pipeline(const std::vector<LabelledRevolution>& revolutions, const daemon::Detection3dStageOptions& options,
                     const Model& model, int repetitions) {
  Timing t;
  daemon::Detection3dStage stage(options);
  daemon::Detection3dOutput out;
  for (int rep = 0; rep < repetitions; ++rep) {
    for (const LabelledRevolution& r : revolutions) {
      const auto start = BenchClock::now();
      stage.process(r.revolution, &model, out);
      t.ms.push_back(ms_since(start));
      if (rep == 0) t.detections += out.frame.detections.size();
    }
  }
  return t;
}

}  // namespace

int bench_pipeline(const BenchOptions& options) {
  std::vector<LabelledRevolution> revolutions;
  daemon::Detection3dStageOptions detection;
  try {
    detection.detection.height.sensor_to_robot = scene_mount(options.scene);
    auto source = render_scene(options.scene, options.seed, options.seconds);
    LabelledRevolution r;
    while (source->next(r)) revolutions.push_back(std::move(r));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench pipeline: %s\n", e.what());
    return 1;
  }
  if (revolutions.empty()) {
    std::fprintf(stderr, "motl bench pipeline: the scene gave no revolutions\n");
    return 1;
  }
  init_libsvm();
  std::vector<Sample> samples = labelled_samples(revolutions, detection);
  if (samples.size() < 200) {
    std::fprintf(stderr, "motl bench pipeline: too few labelled clusters (%zu) to train a model\n", samples.size());
    return 1;
  }
  // The classifier of the paper's last iteration: 2,100 + 2,100 samples.
  std::vector<Sample> training(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(samples.size(), 4200)));
  const SvmOptions svm;
  const auto train_start = BenchClock::now();
  const Model model = train_svm(training, svm, 7);
  const double train_s = ms_since(train_start) / 1000.0;

  const Timing idle = time_pipeline(revolutions, detection, model, options.repetitions);
  // Now with a training in flight on another thread, as the learner thread does in motld. On a
  // machine with a free core the detection figures must not move.
  std::atomic<bool> stop{false};
  std::atomic<int> trainings{0};
  std::thread trainer([&] {
    while (!stop.load()) {
      train_svm(training, svm, 8);
      trainings.fetch_add(1);
    }
  });
  const Timing busy = time_pipeline(revolutions, detection, model, options.repetitions);
  stop = true;
  trainer.join();

  std::printf("motl bench pipeline: %s, seed %llu, %.1f s: %zu revolutions x %d repetitions, model of %zu samples "
              "(%zu support vectors, trained in %.2f s)\n",
              options.scene.c_str(), static_cast<unsigned long long>(options.seed), options.seconds,
              revolutions.size(), options.repetitions, training.size(), model.support_vector_count(), train_s);
  std::printf("detections classified per revolution (mean): %.1f\n",
              static_cast<double>(idle.detections) / static_cast<double>(revolutions.size()));
  std::printf("%-44s %10s %10s %10s\n", "3D pipeline, ms per revolution", "median", "p99", "max");
  std::printf("%-44s %10.3f %10.3f %10.3f\n", "filter+cluster+features+classify", percentile(idle.ms, 0.5),
              percentile(idle.ms, 0.99), percentile(idle.ms, 1.0));
  std::printf("%-44s %10.3f %10.3f %10.3f\n", "  the same while training runs (other thread)", percentile(busy.ms, 0.5),
              percentile(busy.ms, 0.99), percentile(busy.ms, 1.0));
  std::printf("trainings completed meanwhile: %d; p99 while training / idle: %.2f; goal: median <= 3 ms\n",
              trainings.load(), percentile(busy.ms, 0.99) / std::max(percentile(idle.ms, 0.99), 1e-9));
  return 0;
}

}  // namespace motl::tools
