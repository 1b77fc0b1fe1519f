// `motl bench STAGE [--seconds S] [--seed N] [--scene FILE] [--repetitions N]`

#include <string>
#include <vector>

#include "bench.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "labelled_revolutions.hpp"

namespace motl::tools {

namespace {

struct Stage {
  const char* name;
  int (*run)(const BenchOptions&);
  const char* summary;
};

constexpr Stage kStages[] = {
    {"clustering", bench_clustering, "fast adaptive clustering vs the PCL reference: ratio and identical clusters"},
    {"pipeline", bench_pipeline, "3D pipeline per revolution (filter, cluster, features, classify): median, p99"},
    {"training", bench_training, "SVM training time per iteration, detection latency while training"},
    {"legs", bench_legs, "2D leg detector per Hokuyo scan (segments, features, forest, pairs): median, p99"},
    {"upper-body", bench_upper_body, "RGB-D upper-body detector per 640x480 Xtion frame (ROIs, templates, NMS): median, p99"},
    {"scip", bench_scip, "Hokuyo receive path (SCIP framing, sums, decoding, clock): scans/s on one core"},
    {"bag", bench_bag, "VLP-16 from a ROS1 bag vs from a pcap, through the codec: messages/s, revolutions/s"},
    {"tracker", bench_tracker, "tracker with both LiDARs at full rate (3D 10 Hz, legs 40 Hz): median, p99"},
};

std::string stage_list() {
  std::string text = "Stages:\n";
  for (const Stage& s : kStages) {
    std::string line = "  " + std::string(s.name);
    line.resize(14, ' ');
    text += line + s.summary + "\n";
  }
  return text;
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  BenchOptions options;
  options.scene = default_scene_path("atrium");
  std::string name;
  std::vector<std::string> names;
  for (const Stage& s : kStages) names.emplace_back(s.name);
  CLI::App app(
      "Runs one stage's benchmark on revolutions (legs: Hokuyo scans) of the simulated atrium (rendered in "
      "memory) and prints its figures.",
      "motl bench");
  app.footer(stage_list());
  app.add_option("stage", name, "the stage to measure (below)")->required()->check(CLI::IsMember(names));
  app.add_option("--seconds", options.seconds, "simulated seconds of input (default 10)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--seed", options.seed, "scene seed (default 1)");
  app.add_option("--scene", options.scene, "scene file (default: atrium)")->check(CLI::ExistingFile);
  app.add_option("--repetitions", options.repetitions, "timing repetitions, medians reported (default 3)")
      ->check(CLI::Range(1, 1000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  for (const Stage& s : kStages) {
    if (name == s.name) return s.run(options);
  }
  return 2;  // unreachable: IsMember checked the name
}

}  // namespace motl::tools
