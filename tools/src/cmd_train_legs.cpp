// `motl train-legs --recording DIR... --out FILE [--seed N]`: trains the leg detector's random
// forest on simulated Hokuyo recordings and reports how well it does on held-out scans.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_exit.hpp"
#include "commands.hpp"
#include "run_report.hpp"
#include "leg_evaluation.hpp"
#include "leg_scans.hpp"
#include "motl/core/leg_classifier.hpp"
#include "motl/core/leg_detector.hpp"

namespace motl::tools {
namespace {

constexpr const char* kDescription =
    "Trains the 2D leg detector's classifier, a random forest as the ROS leg_detector's (100 trees,\n"
    "depth 8, 20 samples to split, 5 random features per split, Gini, balanced classes), on simulated\n"
    "recordings (`motl sim` writes hokuyo.scip, hokuyo_hits.bin and truth.jsonl). Every scan is decoded\n"
    "as motld decodes it and cut into segments as the detector cuts them (connection 0.06 m, >= 5\n"
    "points); a segment is a leg when more than half of its returns hit a person's leg. Same\n"
    "recordings, --every and --seed give the same model file, byte for byte.\n"
    "\n"
    "Prints the training-set composition, accuracy / precision / recall of the segments on the\n"
    "training and the held-out scans, and the detector's precision / recall of people on the held-out\n"
    "scans (a detection within 0.5 m of a person the scan hit; recall over people with a leg of >= 5\n"
    "returns). Progress goes to stderr.";

// Without --test, every fifth block of 10 s of scans is held out.
constexpr std::uint64_t kBlockScans = 400;  // 10 s at 40 Hz
bool held_out_block(std::uint64_t scan_index) { return (scan_index / kBlockScans) % 5 == 4; }

struct Args {
  std::vector<std::string> recordings, tests;
  std::string out;
  std::uint64_t seed = 1;
  std::uint64_t every = 1;
  bool quiet = false;
};

// Reads the scans of `dir` that `take(index)` selects; calls `use` for each.
template <typename Take, typename Use>
void for_each_scan(const std::string& dir, std::uint64_t every, Take take, Use use) {
  std::unique_ptr<LabelledScanSource> source = open_hokuyo_recording(dir);
  LabelledScan scan;
  for (std::uint64_t index = 0; source->next(scan); ++index) {
    if (index % every == 0 && take(index)) use(scan);
  }
  if (source->unmatched() > 0) {
    std::fprintf(stderr, "motl train-legs: %s: %llu scans without truth skipped\n", dir.c_str(),
                 static_cast<unsigned long long>(source->unmatched()));
  }
}

// "class/part" of most of a segment's returns.
std::string what_it_hit(const std::vector<sim::StepHit>& hits, const std::uint32_t* idx, std::size_t count) {
  std::map<std::string, std::size_t> votes;
  for (std::size_t i = 0; i < count; ++i) {
    const sim::StepHit& h = hits[idx[i]];
    ++votes[std::string(sim::to_string(h.object_class)) + "/" + sim::to_string(h.part)];
  }
  std::string best;
  std::size_t most = 0;
  for (const auto& [what, n] : votes) {
    if (n > most) {
      most = n;
      best = what;
    }
  }
  return best;
}

void print_segments(const char* what, const BinaryScore& s) {
  std::printf("%-22s %8llu segments: accuracy %.4f  precision %.4f  recall %.4f\n", what,
              static_cast<unsigned long long>(s.total()), s.accuracy(), s.precision(), s.recall());
}

int train(const Args& args) {
  const LegSegmentationOptions segmentation;
  const bool split_blocks = args.tests.empty();
  auto training_scan = [&](std::uint64_t index) { return !split_blocks || !held_out_block(index); };

  // 1. Training segments.
  LegSamples samples;
  for (const std::string& dir : args.recordings) {
    const std::size_t before = samples.size(), legs_before = samples.legs();
    std::uint64_t scans = 0;
    for_each_scan(dir, args.every, training_scan, [&](const LabelledScan& s) {
      collect_leg_samples(s, segmentation, samples);
      ++scans;
    });
    if (!args.quiet) {
      std::fprintf(stderr, "%s: %llu scans, %zu segments (%zu legs)\n", dir.c_str(),
                   static_cast<unsigned long long>(scans), samples.size() - before, samples.legs() - legs_before);
    }
  }
  if (samples.size() == 0) throw std::runtime_error("no segments in the training recordings");
  std::printf("training set: %zu segments, %zu legs, %zu other\n", samples.size(), samples.legs(),
              samples.size() - samples.legs());

  // 2. The forest.
  LegForestOptions options;
  options.seed = args.seed;
  const LegForest forest = train_leg_forest(samples.features, samples.is_leg, options, [&](std::uint32_t done) {
    if (!args.quiet && (done % 10 == 0 || done == options.tree_count)) {
      std::fprintf(stderr, "\rtraining: %u / %u trees", done, options.tree_count);
      if (done == options.tree_count) std::fputc('\n', stderr);
    }
  });
  const std::vector<std::uint8_t> bytes = serialize(forest);
  write_file_atomically(args.out, bytes);
  std::printf("model: %s, %zu bytes, seed %llu\n", args.out.c_str(), bytes.size(),
              static_cast<unsigned long long>(args.seed));

  // 3. Scores: training segments, then the held-out scans (segments and people).
  BinaryScore train_score;
  std::vector<double> p(samples.size());
  forest.probabilities(samples.features.data(), samples.size(), p.data());
  for (std::size_t i = 0; i < samples.size(); ++i) train_score.add(samples.is_leg[i] != 0, p[i] >= 0.5);
  print_segments("train (P >= 0.5)", train_score);

  auto shared = std::make_shared<const LegForest>(forest);
  const std::vector<double> thresholds = {0.3, 0.4, 0.5, 0.6, 0.7};
  std::vector<BinaryScore> held_segments(thresholds.size());
  std::vector<PeopleScore> pairs(thresholds.size()), lone(thresholds.size());
  std::vector<LegDetector> pair_detectors, lone_detectors;
  for (double t : thresholds) {
    LegDetectorOptions o;  // the defaults, but for the leg threshold
    o.leg_min_probability = t;
    lone_detectors.emplace_back(shared, LaserMount{}, o);
    o.lone_leg_people = false;
    pair_detectors.emplace_back(shared, LaserMount{}, o);
  }
  const PeopleScoring scoring;
  std::uint64_t held_scans = 0;
  std::map<std::string, std::uint64_t> false_legs;  // at the default threshold, by what they hit
  auto evaluate = [&](const LabelledScan& s) {
    ++held_scans;
    for (std::size_t k = 0; k < thresholds.size(); ++k) {
      score_people(pair_detectors[k].detect(s.scan), s.legs, scoring, pairs[k]);
      score_people(lone_detectors[k].detect(s.scan), s.legs, scoring, lone[k]);
      const LegDetector& d = pair_detectors[k];
      for (std::size_t seg = 0; seg < d.segments().size(); ++seg) {
        const bool truth = is_leg_segment(s.hits, d.segments().data(seg), d.segments().count(seg));
        const bool predicted = d.classified()[seg].probability >= thresholds[k];
        held_segments[k].add(truth, predicted);
        if (thresholds[k] == LegDetectorOptions{}.leg_min_probability && predicted && !truth) {
          ++false_legs[what_it_hit(s.hits, d.segments().data(seg), d.segments().count(seg))];
        }
      }
    }
  };
  if (split_blocks) {
    for (const std::string& dir : args.recordings) {
      for_each_scan(dir, args.every, [](std::uint64_t i) { return held_out_block(i); }, evaluate);
    }
  } else {
    for (const std::string& dir : args.tests) for_each_scan(dir, 1, [](std::uint64_t) { return true; }, evaluate);
  }
  std::printf("held-out: %llu scans (%s)\n", static_cast<unsigned long long>(held_scans),
              split_blocks ? "every fifth 10-s block of the training recordings" : "the --test recordings");
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    char what[64];
    std::snprintf(what, sizeof what, "held-out (P >= %.1f)", thresholds[k]);
    print_segments(what, held_segments[k]);
  }
  std::printf("false legs at P >= %.1f by what most of their returns hit:", LegDetectorOptions{}.leg_min_probability);
  for (const auto& [what, n] : false_legs) std::printf(" %s %llu", what.c_str(), static_cast<unsigned long long>(n));
  std::printf("\n");
  std::printf("people (held-out) by leg_min_probability: pairs only | pairs + lone legs (P >= %.1f, the default)\n",
              LegDetectorOptions{}.lone_leg_min_probability);
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    std::printf("  %.1f: precision %.4f recall %.4f (%llu detections, %llu in view) | precision %.4f recall %.4f\n",
                thresholds[k], pairs[k].precision(), pairs[k].recall(),
                static_cast<unsigned long long>(pairs[k].detections),
                static_cast<unsigned long long>(pairs[k].in_view), lone[k].precision(), lone[k].recall());
  }
  return 0;
}

}  // namespace

int cmd_train_legs(int argc, char** argv) {
  Args args;
  CLI::App app(kDescription, "motl train-legs");
  app.add_option("--recording", args.recordings, "a training recording (repeatable)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--out", args.out, "the model file to write (through FILE.tmp and a rename)")->required();
  app.add_option("--seed", args.seed, "the forest's random seed (default 1)");
  app.add_option("--test", args.tests,
                 "a held-out recording (repeatable); without any, every fifth 10-s block of scans of each "
                 "training recording is held out instead")
      ->check(CLI::ExistingDirectory);
  app.add_option("--every", args.every, "use every N-th scan (default 1; consecutive scans 25 ms apart are alike)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000}));
  app.add_flag("--quiet", args.quiet, "no progress on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  return train(args);
}

}  // namespace motl::tools
