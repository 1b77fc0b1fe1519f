// `motl eval --train DIR --test DIR --mode MODE[,MODE...] --iterations N --out DIR`

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "evaluation.hpp"
#include "motl/core/label_generator.hpp"
#include "motl/daemon/config.hpp"
#include "motl/daemon/perception_config.hpp"
#include "run_report.hpp"
#include "plot.hpp"

namespace motl::tools {

namespace {

constexpr const char* kUsage =
    "usage: motl eval --train DIR --test DIR --out DIR [--mode MODE[,MODE...]] [--iterations N]\n"
    "                 [--test-frames N] [--baseline-samples N] [--baseline-negatives KIND]\n"
    "                 [--min-person-points N]\n"
    "                 [--config FILE] [--set KEY=VALUE]... [--quiet]\n"
    "\n"
    "The paper's experiment on two simulated recordings (`motl sim --out`): online learning on\n"
    "--train (deterministic), the classifier of every iteration scored on --test-frames revolutions\n"
    "of --test (any scene), beside offline classifiers trained on ground-truth clusters of --train.\n"
    "Writes to --out: results.csv and results.md (mode, iteration, samples, wrong positive labels,\n"
    "AP and clustering recall against the strict box of all of a person's returns and against the\n"
    "box of the returns that survive the height filter; the offline baselines; a perfect classifier\n"
    "on the pipeline's clusters), recall.csv (clustering recall by posture, group and range band,\n"
    "the share of people whose surviving points are human-sized, and why the others are missed:\n"
    "merged, split, volume filter, box; also in results.md),\n"
    "pr_online_<mode>.csv and pr_offline.csv (precision-recall of each mode's final online\n"
    "classifier and of the offline one), ap.svg/.png and pr.svg/.png. The same inputs give the same numbers.\n"
    "\n"
    "  --mode MODES             comma-separated label modes, each learned on its own from the same\n"
    "                           recording: 3d-only (default), 3d+2d (needs the recording's\n"
    "                           hokuyo.scip), 3d+rgbd (its xtion.oni: `motl sim --xtion`), all\n"
    "  --iterations N           online iterations to run (default 7, as the paper)\n"
    "  --test-frames N          test revolutions, evenly spread (default 100)\n"
    "  --baseline-samples N     ground-truth positives and as many negatives (default 2100)\n"
    "  --baseline-negatives K   human-sized: the offline negatives are human-sized non-person clusters,\n"
    "                           as the test detections are; both (default): also the old baseline,\n"
    "                           negatives from every non-person cluster (row offline_any_negatives)\n"
    "  --min-person-points N    people with fewer points are don't care (default 10)\n";

std::string write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": write failed");
  return path.string();
}

std::string pr_csv(const Score& s) {
  std::string out = "recall,precision,score\n";
  char line[96];
  for (const PrPoint& p : s.curve) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f\n", p.recall, p.precision, p.score);
    out += line;
  }
  return out;
}

std::vector<std::pair<double, double>> pr_points(const Score& s) {
  std::vector<std::pair<double, double>> points;
  for (const PrPoint& p : s.curve) points.emplace_back(p.recall, p.precision);
  return points;
}

struct ModeRun {
  LabelMode mode = LabelMode::k3dOnly;
  OfflineRunResult result;
  double first_ap = 0.0, last_ap = 0.0;
  Score last;
};

// Recall at the classifier's decision threshold (P(human) >= 0.5), as the paper compares online
// and offline classifiers.
double recall_at_half(const Score& s) {
  double recall = 0.0;
  for (const PrPoint& p : s.curve) {
    if (p.score >= 0.5) recall = std::max(recall, p.recall);
  }
  return recall;
}

// "Which of the paper's observations hold here" (Yan et al. 2018 §V, Figs. 5 and 6).
std::string observations(const std::vector<ModeRun>& runs, const Score& offline) {
  auto find = [&](LabelMode mode) -> const ModeRun* {
    for (const ModeRun& r : runs) {
      if (r.mode == mode) return &r;
    }
    return nullptr;
  };
  std::string md = "\n### The paper's observations, here\n\n";
  char line[400];
  auto holds = [](bool b) { return b ? "holds" : "does not hold"; };
  for (LabelMode mode : {LabelMode::k3dOnly, LabelMode::k3dPlus2d}) {
    if (const ModeRun* r = find(mode)) {
      std::snprintf(line, sizeof line, "- \"%s\" rises with the iterations: %s (AP %.3f at iteration 1, %.3f at the last).\n",
                    to_string(mode), holds(r->last_ap > r->first_ap), r->first_ap, r->last_ap);
      md += line;
    }
  }
  if (const ModeRun* all = find(LabelMode::kAll)) {
    bool above = true;
    std::string others;
    for (const ModeRun& r : runs) {
      if (r.mode == LabelMode::kAll) continue;
      above = above && all->last_ap > r.last_ap;
      std::snprintf(line, sizeof line, "%s%s %.3f", others.empty() ? "" : ", ", to_string(r.mode), r.last_ap);
      others += line;
    }
    std::snprintf(line, sizeof line, "- \"all\" (3D + 2D + RGB-D) ends above every other combination: %s (%.3f; %s).\n",
                  runs.size() > 1 ? holds(above) : "not measured (no other mode run)", all->last_ap, others.c_str());
    md += line;
    std::snprintf(line, sizeof line,
                  "- \"all\" ends at or above the offline baseline: %s (%.3f vs %.3f).\n"
                  "- The online multisensor classifier has a higher recall than the offline one (at P >= 0.5): %s "
                  "(%.3f vs %.3f).\n",
                  holds(all->last_ap >= offline.ap), all->last_ap, offline.ap,
                  holds(recall_at_half(all->last) > recall_at_half(offline)), recall_at_half(all->last),
                  recall_at_half(offline));
    md += line;
  }
  return md;
}

// "3d-only,3d+2d" -> modes, in the order given, without repeats.
std::vector<LabelMode> parse_modes(const std::string& text) {
  std::vector<LabelMode> modes;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const LabelMode mode = daemon::parse_label_mode(text.substr(begin, comma - begin));
    if (std::find(modes.begin(), modes.end(), mode) == modes.end()) modes.push_back(mode);
    begin = comma + 1;
  }
  return modes;
}

// A mode's name as a file-name part: "3d+2d" -> "3d_2d".
std::string file_name(LabelMode mode) {
  std::string name = to_string(mode);
  for (char& c : name) {
    if (c == '+' || c == '-') c = '_';
  }
  return name;
}

}  // namespace

int cmd_eval(int argc, char** argv) {
  std::string train, test_dir, out, modes_arg = "3d-only";
  std::uint32_t iterations = 7;
  TestSetOptions test_options;
  BaselineOptions baseline_options;
  bool quiet = false;
  std::vector<LabelMode> modes;
  ConfigArgs config_args;
  daemon::DaemonConfig config;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (config_args.take(argc, argv, i)) continue;
      if (arg == "--help" || arg == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
      }
      if (arg == "--quiet") {
        quiet = true;
        continue;
      }
      if (i + 1 >= argc) throw std::invalid_argument("missing value after '" + arg + "'");
      const std::string value = argv[++i];
      if (arg == "--train") {
        train = value;
      } else if (arg == "--test") {
        test_dir = value;
      } else if (arg == "--out") {
        out = value;
      } else if (arg == "--mode") {
        modes_arg = value;
      } else if (arg == "--iterations") {
        iterations = static_cast<std::uint32_t>(std::stoul(value));
        if (iterations == 0) throw std::invalid_argument("--iterations must be at least 1");
      } else if (arg == "--test-frames") {
        test_options.frames = std::stoul(value);
      } else if (arg == "--baseline-samples") {
        baseline_options.positives = baseline_options.negatives = std::stoul(value);
      } else if (arg == "--baseline-negatives") {
        if (value != "human-sized" && value != "both") {
          throw std::invalid_argument("--baseline-negatives must be human-sized or both");
        }
        baseline_options.any_negatives = value == "both";
      } else if (arg == "--min-person-points") {
        test_options.min_person_points = static_cast<std::uint32_t>(std::stoul(value));
      } else {
        throw std::invalid_argument("unexpected argument '" + arg + "'");
      }
    }
    if (train.empty() || test_dir.empty() || out.empty()) throw std::invalid_argument("--train, --test and --out are required");
    modes = parse_modes(modes_arg);
    config_args.overrides.push_back("learner.max_iterations=" + std::to_string(iterations));
    config = daemon::load_config(config_args.file, config_args.overrides);
  } catch (const daemon::ConfigError& e) {
    std::fprintf(stderr, "motl eval: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl eval: %s\n\n%s", e.what(), kUsage);
    return 2;
  }

  init_libsvm();
  const auto started = std::chrono::steady_clock::now();
  std::filesystem::create_directories(out);
  OfflineRunOptions run;
  run.perception = daemon::perception_options(config);
  use_recording_mount(train, config, run.perception);  // both recordings come from the same robot
  run.deterministic = true;
  run.stop_after_iterations = iterations;
  run.progress = !quiet;

  // One online run per mode, each from scratch on the same recording.
  std::vector<ModeRun> runs;
  for (LabelMode mode : modes) {
    OfflineRunOptions mode_run = run;
    mode_run.perception.tracking.labels.mode = mode;
    mode_run.out_dir = std::filesystem::path(out) / "models" / file_name(mode);
    if (!quiet) std::fprintf(stderr, "motl eval: online learning (%s) on %s\n", to_string(mode), train.c_str());
    ModeRun r;
    r.mode = mode;
    r.result = run_recording(train, mode_run);
    if (!r.result.has_truth) throw std::runtime_error(train + ": no ground truth (vlp16_hits.bin)");
    runs.push_back(std::move(r));
  }
  if (!quiet) std::fprintf(stderr, "motl eval: offline baselines from %s\n", train.c_str());
  const Baselines baselines = train_offline_baselines(train, run.perception.detection,
                                                      run.perception.learner.learner.svm, baseline_options);
  if (!quiet) std::fprintf(stderr, "motl eval: test set from %s\n", test_dir.c_str());
  const TestSet test = build_test_set(test_dir, run.perception.detection, test_options);

  // results.csv keeps its first nine columns; the surviving-box scores and the segmentation's
  // ceiling come after them.
  std::string csv =
      "mode,classifier,iteration,positives,negatives,wrong_positives,wrong_positive_rate,ap,clustering_recall,"
      "ap_surviving,clustering_recall_surviving,human_sized_share\n";
  std::string md =
      "| mode | classifier | iteration | samples (+/-) | wrong positives | AP | AP (surviving box) | clustering "
      "recall | recall (surviving box) |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  char line[400];
  // One row of both tables; the Markdown one shows "–" for what does not apply.
  auto add_row = [&](const char* mode, const char* classifier, const char* md_classifier, const std::string& iteration,
                     std::size_t positives, std::size_t negatives, std::size_t wrong, const Score& strict,
                     const Score& surviving, bool has_samples) {
    const double wrong_rate = positives ? static_cast<double>(wrong) / static_cast<double>(positives) : 0.0;
    std::snprintf(line, sizeof line, "%s,%s,%s,%zu,%zu,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", mode, classifier,
                  iteration.empty() ? "0" : iteration.c_str(), positives, negatives, wrong, wrong_rate, strict.ap,
                  test.clustering_recall(), surviving.ap, test.clustering_recall_surviving(),
                  test.human_sized_share());
    csv += line;
    char samples[64] = "–", wrong_text[64] = "–";
    if (has_samples) {
      std::snprintf(samples, sizeof samples, "%zu / %zu", positives, negatives);
      std::snprintf(wrong_text, sizeof wrong_text, "%zu (%.1f%%)", wrong, 100.0 * wrong_rate);
    }
    std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %s | %.3f | %.3f | %.3f | %.3f |\n",
                  iteration.empty() ? "–" : mode, md_classifier,
                  iteration.empty() ? "–" : iteration.c_str(), samples, wrong_text, strict.ap, surviving.ap,
                  test.clustering_recall(), test.clustering_recall_surviving());
    md += line;
  };
  PlotSpec ap_plot;
  ap_plot.title = "AP of the 3D classifier per iteration";
  ap_plot.x_label = "iteration";
  ap_plot.y_label = "average precision";
  ap_plot.x_min = 0;
  ap_plot.x_max = 1.0;
  ap_plot.x_integer = true;
  PlotSpec pr_plot;
  pr_plot.title = "Precision-recall on the test frames";
  pr_plot.x_label = "recall";
  pr_plot.y_label = "precision";
  const std::filesystem::path dir(out);
  for (ModeRun& m : runs) {
    std::vector<std::pair<double, double>> ap_points;
    Score last_online;
    for (const IterationRecord& r : m.result.iterations) {
      const Score s = score_model(test, *r.model);
      add_row(to_string(m.mode), "online", "online", std::to_string(r.iteration), r.positives, r.negatives,
              r.wrong_positives, s, score_model(test, *r.model, TruthBox::kSurviving), true);
      ap_points.emplace_back(r.iteration, s.ap);
      if (ap_points.size() == 1) m.first_ap = s.ap;
      m.last_ap = s.ap;
      last_online = s;
    }
    m.last = last_online;
    ap_plot.x_max = std::max<double>(ap_plot.x_max, static_cast<double>(m.result.iterations.size()));
    ap_plot.series.push_back({std::string("online ") + to_string(m.mode), ap_points, true, false});
    pr_plot.series.push_back({std::string("online ") + to_string(m.mode) + ", iteration " +
                                  std::to_string(m.result.iterations.size()),
                              pr_points(last_online), false, false});
    write_file(dir / (std::string("pr_online_") + file_name(m.mode) + ".csv"), pr_csv(last_online));
  }
  const Score offline = score_model(test, *baselines.human_sized.model);
  add_row("offline", "offline", "offline (ground truth, human-sized negatives)", "", baselines.human_sized.positives,
          baselines.human_sized.negatives, 0, offline,
          score_model(test, *baselines.human_sized.model, TruthBox::kSurviving), true);
  if (baselines.any.model) {
    add_row("offline", "offline_any_negatives", "offline (ground truth, any negatives)", "", baselines.any.positives,
            baselines.any.negatives, 0, score_model(test, *baselines.any.model),
            score_model(test, *baselines.any.model, TruthBox::kSurviving), true);
  }
  const Score perfect = score_perfect(test, TruthBox::kStrict);
  add_row("ceiling", "perfect", "perfect classifier (segmentation ceiling)", "", 0, 0, 0, perfect,
          score_perfect(test, TruthBox::kSurviving), false);
  std::snprintf(line, sizeof line,
                "\nTest set: %zu revolutions of %s, %zu people counted (%zu don't care, < %u points; %zu counted by "
                "their surviving points), %zu human-sized clusters. Training: %s, %llu revolutions.\n"
                "Segmentation ceiling: %.1f%% of counted people have surviving points (height filter %.2f..%.2f m) "
                "whose box passes the volume filter.\n",
                test.frames, test_dir.c_str(), test.people, test.dont_care_people, test_options.min_person_points,
                test.people_surviving, test.clusters.size(), train.c_str(),
                static_cast<unsigned long long>(runs.front().result.revolutions), 100.0 * test.human_sized_share(),
                run.perception.detection.detection.height.z_min_m, run.perception.detection.detection.height.z_max_m);
  md += line;

  // Clustering recall by posture, group and range band (recall.csv, and results.md).
  std::string recall_csv =
      "breakdown,value,people,clustered,recall,people_surviving,clustered_surviving,recall_surviving,"
      "human_sized,human_sized_share";
  for (std::size_t m = 1; m < kMissKinds; ++m) recall_csv += std::string(",") + to_string(static_cast<Miss>(m));
  recall_csv += "\n";
  std::string misses_md =
      "\nWhy counted people have no cluster (strict box), share of the counted people: merged with another "
      "person, with structure (furniture, walls, clutter) or with a mover, split, their own cluster but not "
      "human-sized, their own human-sized cluster with IoU <= 0.5, no cluster at all.\n\n"
      "| people | counted | merged person | merged structure | merged mover | split | volume filter | box | "
      "no cluster |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  md += "\n| people | counted | clustering recall | counted (surviving) | recall (surviving box) | human-sized "
        "surviving box |\n|---|---:|---:|---:|---:|---:|\n";
  for (const RecallRow& r : recall_breakdown(test)) {
    const double recall = TestSet::ratio(r.clustered, r.people);
    const double recall_s = TestSet::ratio(r.clustered_surviving, r.people_surviving);
    const double share = TestSet::ratio(r.human_sized, r.people);
    std::snprintf(line, sizeof line, "%s,%s,%zu,%zu,%.4f,%zu,%zu,%.4f,%zu,%.4f\n", r.breakdown.c_str(),
                  r.value.c_str(), r.people, r.clustered, recall, r.people_surviving, r.clustered_surviving, recall_s,
                  r.human_sized, share);
    recall_csv.append(line, std::strlen(line) - 1);  // without the newline: the misses follow
    for (std::size_t m = 1; m < kMissKinds; ++m) recall_csv += "," + std::to_string(r.misses[m]);
    recall_csv += "\n";
    std::string misses_row = std::string("| ") + (r.breakdown == "all" ? "all" : r.value.c_str()) + " | " +
                             std::to_string(r.people);
    for (std::size_t m = 1; m < kMissKinds; ++m) {
      std::snprintf(line, sizeof line, " | %.3f", TestSet::ratio(r.misses[m], r.people));
      misses_row += line;
    }
    misses_md += misses_row + " |\n";
    std::snprintf(line, sizeof line, "| %s | %zu | %.3f | %zu | %.3f | %.3f |\n",
                  r.breakdown == "all" ? "all" : r.value.c_str(), r.people, recall, r.people_surviving, recall_s,
                  share);
    md += line;
  }

  md += misses_md;
  md += observations(runs, offline);

  write_file(dir / "results.csv", csv);
  write_file(dir / "results.md", md);
  write_file(dir / "recall.csv", recall_csv);
  write_file(dir / "pr_offline.csv", pr_csv(offline));
  ap_plot.series.push_back({"offline", {{0.0, offline.ap}, {ap_plot.x_max, offline.ap}}, false, true});
  ap_plot.series.push_back({"perfect classifier", {{0.0, perfect.ap}, {ap_plot.x_max, perfect.ap}}, false, true});
  write_plot(ap_plot, dir / "ap");
  pr_plot.series.push_back({"offline", pr_points(offline), false, true});
  write_plot(pr_plot, dir / "pr");

  std::fputs(md.c_str(), stdout);
  std::printf("motl eval: wrote %s (%.1f s)\n", out.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return 0;
}

}  // namespace motl::tools
