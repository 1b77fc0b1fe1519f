// `motl eval --train DIR|--train-bag BAG --test DIR|--test-bag BAG [--test-annotations FILE]
//  --mode MODE[,MODE...] --iterations N --out DIR`

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <optional>
#include <string>
#include <tuple>

#include <CLI/CLI.hpp>

#include "bag_recording.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "evaluation.hpp"
#include "motl/core/label_generator.hpp"
#include "motl/daemon/config.hpp"
#include "motl/daemon/perception_config.hpp"
#include "motl/sim/object_class.hpp"
#include "run_report.hpp"
#include "plot.hpp"

namespace motl::tools {

namespace {

constexpr const char* kDescription =
    "The paper's experiment: online learning on --train (a `motl sim` recording, any recording directory, or\n"
    "--train-bag, deterministic), the classifier of every iteration scored on a test set of another recording\n"
    "(--test DIR or --test-bag BAG): --test-frames revolutions of a simulated recording scored against its ground\n"
    "truth, or the frames --test-annotations annotates (README \"Evaluation on annotated frames\"). Beside them, an\n"
    "offline classifier trained on the ground-truth clusters of --train (when it is simulated) and a perfect\n"
    "classifier on the pipeline's clusters.\n"
    "Writes to --out: results.csv and results.md (mode, iteration, samples, wrong positive labels, AP and\n"
    "clustering recall against the strict box of all of a person's returns and against the box of the returns that\n"
    "survive the height filter; the offline baselines; the perfect classifier; what each iteration's wrong positive\n"
    "labels were, by the class most of their points hit), recall.csv (clustering recall by\n"
    "posture, group and range band, the share of people whose surviving points are human-sized, and why the others\n"
    "are missed), classifier_recall.csv (whom the offline and each mode's final online classifier find at P >= 0.5,\n"
    "by the same rows), pr_online_<mode>.csv and pr_offline.csv (precision-recall of each mode's final online\n"
    "classifier and of the offline one), ap.svg/.png and pr.svg/.png. The same inputs give the same numbers.";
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
// What the wrong positive labels were at each mode's iterations, by the class most of each
// cluster's points hit (simulator truth; nothing without it).
std::string wrong_positives_md(const std::vector<ModeRun>& runs) {
  using sim::ObjectClass;
  const std::pair<const char*, std::vector<ObjectClass>> columns[] = {
      {"furniture", {ObjectClass::kFurniture}},
      {"trolley", {ObjectClass::kTrolley}},
      {"cleaning machine", {ObjectClass::kCleaningMachine}},
      {"wall, pillar", {ObjectClass::kWall, ObjectClass::kPillar}},
      {"clutter", {ObjectClass::kClutter}},
      {"other", {ObjectClass::kNone, ObjectClass::kFloor, ObjectClass::kCeiling}},
  };
  std::string md =
      "\nWhat the wrong positive labels were: the class most of each cluster's points hit, and how many of them "
      "overlap a person's box (a sitter on a bench, a trolley's pusher).\n\n| mode | iteration | wrong positives";
  for (const auto& c : columns) md += std::string(" | ") + c.first;
  md += " | overlapping a person |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  bool any = false;
  for (const ModeRun& m : runs) {
    if (!m.result.has_truth) continue;
    for (const IterationRecord& r : m.result.iterations) {
      any = true;
      md += std::string("| ") + to_string(m.mode) + " | " + std::to_string(r.iteration) + " | " +
            std::to_string(r.wrong_positives);
      for (const auto& c : columns) {
        std::size_t n = 0;
        for (const ObjectClass k : c.second) n += r.wrong_positive_classes[static_cast<std::size_t>(k)];
        md += " | " + std::to_string(n);
      }
      md += " | " + std::to_string(r.wrong_positives_touching_person) + " |\n";
    }
  }
  if (!any) return std::string();
  md +=
      "\nThe negative labels: how many came from trajectories (human-sized: the N-expert's static ones and the "
      "movers the P-expert rejected), the rest from the volume filter, how many were mostly a person (often a "
      "fragment: legs, a person merged with a wall) and how many match a person's box as the evaluation does (IoU > "
      "0.5).\n\n"
      "| mode | iteration | negatives | from trajectories | mostly a person | of them from trajectories | matching a "
      "person |\n|---|---:|---:|---:|---:|---:|---:|\n";
  for (const ModeRun& m : runs) {
    if (!m.result.has_truth) continue;
    for (const IterationRecord& r : m.result.iterations) {
      md += std::string("| ") + to_string(m.mode) + " | " + std::to_string(r.iteration) + " | " +
            std::to_string(r.negatives) + " | " + std::to_string(r.trajectory_negatives) + " | " +
            std::to_string(r.wrong_negatives) + " | " + std::to_string(r.wrong_trajectory_negatives) + " | " +
            std::to_string(r.negatives_matching_person) + " |\n";
    }
  }
  return md;
}

// Whom each final classifier finds, at P >= 0.5, by posture, group and range band (results.md
// and classifier_recall.csv); the clustering recall is each row's ceiling.
std::string classifier_recall_md(const TestSet& test, const std::vector<ModeRun>& runs, const Model* offline,
                                 const std::filesystem::path& dir) {
  std::vector<std::pair<std::string, std::vector<ClassifierRecallRow>>> columns;
  if (offline != nullptr) columns.emplace_back("offline", classifier_recall_breakdown(test, cluster_scores(test, *offline)));
  for (const ModeRun& m : runs) {
    if (m.result.iterations.empty()) continue;
    columns.emplace_back(std::string("online ") + to_string(m.mode),
                         classifier_recall_breakdown(test, cluster_scores(test, *m.result.iterations.back().model)));
  }
  if (columns.empty()) return std::string();
  std::string csv = "breakdown,value,people,clustered,classifier,found,recall\n";
  std::string md =
      "\nWhom the classifiers find: the share of the counted people that a cluster matched to them (strict box) "
      "scoring P >= 0.5 finds, for the offline classifier and each mode's final online one; the clustering recall "
      "is each row's ceiling.\n\n| people | counted | clustering recall";
  std::string rule = "|---|---:|---:";
  for (const auto& c : columns) {
    md += " | " + c.first;
    rule += "|---:";
  }
  md += " |\n" + rule + "|\n";
  char line[200];
  const std::vector<ClassifierRecallRow>& first = columns.front().second;
  for (std::size_t i = 0; i < first.size(); ++i) {
    const ClassifierRecallRow& r = first[i];
    std::snprintf(line, sizeof line, "| %s | %zu | %.3f", r.breakdown == "all" ? "all" : r.value.c_str(), r.people,
                  TestSet::ratio(r.clustered, r.people));
    md += line;
    for (const auto& c : columns) {
      const ClassifierRecallRow& cr = c.second[i];  // the same rows: the same test set
      std::snprintf(line, sizeof line, " | %.3f", TestSet::ratio(cr.found, cr.people));
      md += line;
      std::snprintf(line, sizeof line, "%s,%s,%zu,%zu,%s,%zu,%.4f\n", cr.breakdown.c_str(), cr.value.c_str(),
                    cr.people, cr.clustered, c.first.c_str(), cr.found, TestSet::ratio(cr.found, cr.people));
      csv += line;
    }
    md += " |\n";
  }
  write_file(dir / "classifier_recall.csv", csv);
  return md;
}

std::string observations(const std::vector<ModeRun>& runs, const Score* offline) {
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
    if (const ModeRun* r = find(mode); r != nullptr && !r->result.iterations.empty()) {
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
      if (r.result.iterations.empty()) {
        // A mode that never trained has no classifier to compare (too few labels in the recording).
        std::snprintf(line, sizeof line, "%s%s no iteration", others.empty() ? "" : ", ", to_string(r.mode));
        others += line;
        continue;
      }
      above = above && all->last_ap > r.last_ap;
      std::snprintf(line, sizeof line, "%s%s %.3f", others.empty() ? "" : ", ", to_string(r.mode), r.last_ap);
      others += line;
    }
    std::snprintf(line, sizeof line, "- \"all\" (3D + 2D + RGB-D) ends above every other combination: %s (%.3f; %s).\n",
                  runs.size() > 1 ? holds(above) : "not measured (no other mode run)", all->last_ap, others.c_str());
    md += line;
    if (offline == nullptr) {
      md += "- \"all\" against the offline baseline: not measured (the training recording has no ground truth).\n";
      return md;
    }
    std::snprintf(line, sizeof line,
                  "- \"all\" ends at or above the offline baseline: %s (%.3f vs %.3f).\n"
                  "- The online multisensor classifier has a higher recall than the offline one (at P >= 0.5): %s "
                  "(%.3f vs %.3f).\n",
                  holds(all->last_ap >= offline->ap), all->last_ap, offline->ap,
                  holds(recall_at_half(all->last) > recall_at_half(*offline)), recall_at_half(all->last),
                  recall_at_half(*offline));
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
  std::string train, train_bag, test_dir, test_bag, annotations_path, out, modes_arg = "3d-only";
  std::string baseline_negatives = "both";
  std::uint32_t iterations = 7;
  std::size_t baseline_samples = 2100;
  TestSetOptions test_options;
  BaselineOptions baseline_options;
  bool quiet = false;
  std::optional<std::string> config_file;
  std::vector<std::string> overrides;
  BagTopicOptions topic_options;
  CLI::App app(kDescription, "motl eval");
  CLI::Option* train_option = app.add_option("--train", train, "recording to learn on")->check(CLI::ExistingDirectory);
  app.add_option("--train-bag", train_bag, "a ROS1 bag to learn on (imported into "
                                                                           "OUT/train-recording)")
                                      ->check(CLI::ExistingFile)
                                      ->excludes(train_option);
  CLI::Option* test_option = app.add_option("--test", test_dir, "recording to test on")->check(CLI::ExistingDirectory);
  app.add_option("--test-bag", test_bag, "a ROS1 bag to test on (imported into "
                                                                        "OUT/test-recording; needs --test-annotations)")
                                     ->check(CLI::ExistingFile)
                                     ->excludes(test_option);
  app.add_option("--test-annotations", annotations_path,
                 "annotated frames of the test recording (annotations.jsonl: `motl annotate`); without it the test "
                 "recording's simulator truth is used")
      ->check(CLI::ExistingFile);
  app.add_option("--out", out, "output directory")->required();
  app.add_option("--mode", modes_arg,
                 "comma-separated label modes, each learned on its own from the same recording: 3d-only, 3d+2d (needs "
                 "the recording's 2D LiDAR), 3d+rgbd (its depth camera: `motl sim --xtion`), all")
      ->capture_default_str();
  app.add_option("--iterations", iterations, "online iterations to run (as the paper)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--test-frames", test_options.frames, "test revolutions, evenly spread (simulator truth)")
      ->capture_default_str();
  app.add_option("--baseline-samples", baseline_samples, "ground-truth positives and as many negatives")
      ->capture_default_str();
  app.add_option("--baseline-negatives", baseline_negatives,
                 "human-sized: the offline negatives are human-sized non-person clusters, as the test detections "
                 "are; both: also the old baseline, negatives from every non-person cluster (row offline_any_negatives)")
      ->check(CLI::IsMember({"human-sized", "both"}))
      ->capture_default_str();
  app.add_option("--min-person-points", test_options.min_person_points, "people with fewer points are don't care")
      ->capture_default_str();
  app.add_option("--config", config_file, "motld configuration (the same keys; README)")->check(CLI::ExistingFile);
  app.add_option("--set", overrides, "override one key, e.g. --set learner.svm_c=8 (repeatable)");
  topic_options.add(app, nullptr);
  app.add_flag("--quiet", quiet, "no progress on stderr");
  std::vector<LabelMode> modes;
  daemon::DaemonConfig config;
  try {
    app.parse(argc, argv);
    if (train.empty() && train_bag.empty()) throw CLI::RequiredError("--train or --train-bag");
    if (test_dir.empty() && test_bag.empty()) throw CLI::RequiredError("--test or --test-bag");
    if (!test_bag.empty() && annotations_path.empty())
      throw CLI::ValidationError("--test-bag", "a bag has no ground truth: give its --test-annotations");
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  baseline_options.positives = baseline_options.negatives = baseline_samples;
  baseline_options.any_negatives = baseline_negatives == "both";
  try {
    modes = parse_modes(modes_arg);
    overrides.push_back("learner.max_iterations=" + std::to_string(iterations));
    config = daemon::load_config(config_file, overrides);
  } catch (const daemon::ConfigError& e) {
    std::fprintf(stderr, "motl eval: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl eval: %s\n", e.what());
    return 2;
  }
  std::filesystem::create_directories(out);
  const BagTopics topics = topic_options.topics(config.bag);
  for (auto [bag, dir, name] : {std::tuple<const std::string&, std::string&, const char*>{train_bag, train, "train"},
                                std::tuple<const std::string&, std::string&, const char*>{test_bag, test_dir, "test"}}) {
    if (bag.empty()) continue;
    dir = (std::filesystem::path(out) / (std::string(name) + "-recording")).string();
    const BagImport imported = import_bag(bag, dir, topics, quiet);
    if (!quiet) std::fprintf(stderr, "motl eval: %s\n", describe(imported, bag, topics, dir).c_str());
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

  // The test set first: a bad annotation file is refused before the long work.
  if (!quiet)
    std::fprintf(stderr, "motl eval: test set from %s%s%s\n", test_dir.c_str(),
                 annotations_path.empty() ? "" : ", frames annotated in ", annotations_path.c_str());
  const TestSet test =
      annotations_path.empty()
          ? build_test_set(test_dir, run.perception.detection, test_options)
          : build_annotated_test_set(test_dir, read_annotations(annotations_path), run.perception.detection, test_options);
  if (test.frames == 0) throw std::runtime_error(test_dir + ": no test frames");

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
    runs.push_back(std::move(r));
  }
  // The offline baselines need the training recording's ground truth (a simulated one).
  std::optional<Baselines> baselines;
  if (runs.front().result.has_truth) {
    if (!quiet) std::fprintf(stderr, "motl eval: offline baselines from %s\n", train.c_str());
    baselines = train_offline_baselines(train, run.perception.detection, run.perception.learner.learner.svm,
                                        baseline_options);
  } else if (!quiet) {
    std::fprintf(stderr, "motl eval: %s has no ground truth (vlp16_hits.bin): no offline baseline\n", train.c_str());
  }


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
  std::optional<Score> offline;
  if (baselines) {
    offline = score_model(test, *baselines->human_sized.model);
    add_row("offline", "offline", "offline (ground truth, human-sized negatives)", "", baselines->human_sized.positives,
            baselines->human_sized.negatives, 0, *offline,
            score_model(test, *baselines->human_sized.model, TruthBox::kSurviving), true);
    if (baselines->any.model) {
      add_row("offline", "offline_any_negatives", "offline (ground truth, any negatives)", "",
              baselines->any.positives, baselines->any.negatives, 0, score_model(test, *baselines->any.model),
              score_model(test, *baselines->any.model, TruthBox::kSurviving), true);
    }
  }
  const Score perfect = score_perfect(test, TruthBox::kStrict);
  add_row("ceiling", "perfect", "perfect classifier (segmentation ceiling)", "", 0, 0, 0, perfect,
          score_perfect(test, TruthBox::kSurviving), false);
  std::snprintf(line, sizeof line,
                "\nTest set: %zu revolutions of %s%s%s, %zu people counted (%zu don't care: < %u points%s; %zu counted "
                "by their surviving points), %zu human-sized clusters. Training: %s, %llu revolutions.\n"
                "Segmentation ceiling: %.1f%% of counted people have surviving points (height filter %.2f..%.2f m) "
                "whose box passes the volume filter.\n",
                test.frames, test_dir.c_str(), annotations_path.empty() ? "" : " annotated in ",
                annotations_path.c_str(), test.people, test.dont_care_people, test_options.min_person_points,
                annotations_path.empty() ? "" : ", group or dont_care boxes",
                test.people_surviving, test.clusters.size(), train.c_str(),
                static_cast<unsigned long long>(runs.front().result.revolutions), 100.0 * test.human_sized_share(),
                run.perception.detection.detection.height.z_min_m, run.perception.detection.detection.height.z_max_m);
  md += line;
  if (!baselines) md += "No offline baseline: the training recording has no ground truth (a bag or a real capture).\n";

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
  md += classifier_recall_md(test, runs, baselines && baselines->human_sized.model ? &*baselines->human_sized.model : nullptr, dir);
  md += wrong_positives_md(runs);
  md += observations(runs, offline ? &*offline : nullptr);

  write_file(dir / "results.csv", csv);
  write_file(dir / "results.md", md);
  write_file(dir / "recall.csv", recall_csv);
  if (offline) {
    write_file(dir / "pr_offline.csv", pr_csv(*offline));
    ap_plot.series.push_back({"offline", {{0.0, offline->ap}, {ap_plot.x_max, offline->ap}}, false, true});
  }
  ap_plot.series.push_back({"perfect classifier", {{0.0, perfect.ap}, {ap_plot.x_max, perfect.ap}}, false, true});
  write_plot(ap_plot, dir / "ap");
  if (offline) pr_plot.series.push_back({"offline", pr_points(*offline), false, true});
  write_plot(pr_plot, dir / "pr");

  std::fputs(md.c_str(), stdout);
  std::printf("motl eval: wrote %s (%.1f s)\n", out.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return 0;
}

}  // namespace motl::tools
