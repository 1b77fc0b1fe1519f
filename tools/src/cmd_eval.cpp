// `motl eval --train DIR --test DIR --mode MODE[,MODE...] --iterations N --out DIR`

#include <algorithm>
#include <chrono>
#include <cstdio>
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
#include "svg_plot.hpp"

namespace motl::tools {

namespace {

constexpr const char* kUsage =
    "usage: motl eval --train DIR --test DIR --out DIR [--mode MODE[,MODE...]] [--iterations N]\n"
    "                 [--test-frames N] [--baseline-samples N] [--min-person-points N]\n"
    "                 [--config FILE] [--set KEY=VALUE]... [--quiet]\n"
    "\n"
    "The paper's experiment on two simulated recordings (`motl sim --out`): online learning on\n"
    "--train (deterministic), the classifier of every iteration scored on --test-frames revolutions\n"
    "of --test, beside an offline classifier trained on ground-truth clusters of --train. Writes to\n"
    "--out: results.csv and results.md (mode, iteration, samples, wrong positive labels, AP,\n"
    "clustering recall; and the offline baseline), pr_online_<mode>.csv and pr_offline.csv\n"
    "(precision-recall of each mode's final online classifier and of the offline one), ap.svg and\n"
    "pr.svg. The same inputs give the same numbers.\n"
    "\n"
    "  --mode MODES             comma-separated label modes, each learned on its own from the same\n"
    "                           recording: 3d-only (default), 3d+2d (needs the recording's\n"
    "                           hokuyo.scip); 3d+rgbd and all need the RGB-D detector (not yet built)\n"
    "  --iterations N           online iterations to run (default 7, as the paper)\n"
    "  --test-frames N          test revolutions, evenly spread (default 100)\n"
    "  --baseline-samples N     ground-truth positives and as many negatives (default 2100)\n"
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
};

// "3d-only,3d+2d" -> modes, in the order given, without repeats.
std::vector<LabelMode> parse_modes(const std::string& text) {
  std::vector<LabelMode> modes;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const LabelMode mode = daemon::parse_label_mode(text.substr(begin, comma - begin));
    if (mode == LabelMode::k3dPlusRgbd || mode == LabelMode::kAll) {
      throw std::invalid_argument(std::string("mode '") + to_string(mode) +
                                  "' needs the RGB-D upper-body detector, which this build does not have yet");
    }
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
  if (!quiet) std::fprintf(stderr, "motl eval: offline baseline from %s\n", train.c_str());
  std::size_t baseline_positives = 0, baseline_negatives = 0;
  const Model baseline = train_offline_baseline(train, run.perception.detection, run.perception.learner.learner.svm,
                                                baseline_options, &baseline_positives, &baseline_negatives);
  if (!quiet) std::fprintf(stderr, "motl eval: test set from %s\n", test_dir.c_str());
  const TestSet test = build_test_set(test_dir, run.perception.detection, test_options);

  std::string csv =
      "mode,classifier,iteration,positives,negatives,wrong_positives,wrong_positive_rate,ap,clustering_recall\n";
  std::string md = "| mode | classifier | iteration | samples (+/-) | wrong positives | AP | clustering recall |\n"
                   "|---|---|---:|---:|---:|---:|---:|\n";
  char line[320];
  PlotSpec ap_plot;
  ap_plot.title = "AP of the 3D classifier per iteration";
  ap_plot.x_label = "iteration";
  ap_plot.y_label = "average precision";
  ap_plot.x_min = 0;
  ap_plot.x_max = 1.0;
  PlotSpec pr_plot;
  pr_plot.title = "Precision-recall on the test frames";
  pr_plot.x_label = "recall";
  pr_plot.y_label = "precision";
  const std::filesystem::path dir(out);
  for (const ModeRun& m : runs) {
    std::vector<std::pair<double, double>> ap_points;
    Score last_online;
    for (const IterationRecord& r : m.result.iterations) {
      const Score s = score_model(test, *r.model);
      const double wrong_rate =
          r.positives ? static_cast<double>(r.wrong_positives) / static_cast<double>(r.positives) : 0.0;
      std::snprintf(line, sizeof line, "%s,online,%u,%zu,%zu,%zu,%.4f,%.4f,%.4f\n", to_string(m.mode), r.iteration,
                    r.positives, r.negatives, r.wrong_positives, wrong_rate, s.ap, test.clustering_recall());
      csv += line;
      std::snprintf(line, sizeof line, "| %s | online | %u | %zu / %zu | %zu (%.1f%%) | %.3f | %.3f |\n",
                    to_string(m.mode), r.iteration, r.positives, r.negatives, r.wrong_positives, 100.0 * wrong_rate,
                    s.ap, test.clustering_recall());
      md += line;
      ap_points.emplace_back(r.iteration, s.ap);
      last_online = s;
    }
    ap_plot.x_max = std::max<double>(ap_plot.x_max, static_cast<double>(m.result.iterations.size()));
    ap_plot.series.push_back({std::string("online ") + to_string(m.mode), ap_points, true, false});
    pr_plot.series.push_back({std::string("online ") + to_string(m.mode) + ", last iteration", pr_points(last_online),
                              false, false});
    write_file(dir / (std::string("pr_online_") + file_name(m.mode) + ".csv"), pr_csv(last_online));
  }
  const Score offline = score_model(test, baseline);
  std::snprintf(line, sizeof line, "offline,offline,0,%zu,%zu,0,0.0000,%.4f,%.4f\n", baseline_positives,
                baseline_negatives, offline.ap, test.clustering_recall());
  csv += line;
  std::snprintf(line, sizeof line, "| – | offline (ground truth) | – | %zu / %zu | 0 (0.0%%) | %.3f | %.3f |\n",
                baseline_positives, baseline_negatives, offline.ap, test.clustering_recall());
  md += line;
  std::snprintf(line, sizeof line,
                "\nTest set: %zu revolutions of %s, %zu people counted (%zu don't care, < %u points), %zu "
                "human-sized clusters. Training: %s, %llu revolutions.\n",
                test.frames, test_dir.c_str(), test.people, test.dont_care_people, test_options.min_person_points,
                test.clusters.size(), train.c_str(), static_cast<unsigned long long>(runs.front().result.revolutions));
  md += line;

  write_file(dir / "results.csv", csv);
  write_file(dir / "results.md", md);
  write_file(dir / "pr_offline.csv", pr_csv(offline));
  ap_plot.series.push_back({"offline", {{0.0, offline.ap}, {ap_plot.x_max, offline.ap}}, false, true});
  write_file(dir / "ap.svg", render_svg(ap_plot));
  pr_plot.series.push_back({"offline", pr_points(offline), false, true});
  write_file(dir / "pr.svg", render_svg(pr_plot));

  std::fputs(md.c_str(), stdout);
  std::printf("motl eval: wrote %s (%.1f s)\n", out.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return 0;
}

}  // namespace motl::tools
