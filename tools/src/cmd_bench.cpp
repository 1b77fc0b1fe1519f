// `motl bench STAGE [--seconds S] [--seed N] [--scene FILE] [--repetitions N]`

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "bench.hpp"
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

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: motl bench STAGE [--seconds S] [--seed N] [--scene FILE] [--repetitions N]\n\n"
               "Runs one stage's benchmark on revolutions (legs: Hokuyo scans) of the simulated atrium\n"
               "(rendered in memory) and prints its figures. Stages:\n");
  for (const Stage& s : kStages) std::fprintf(out, "  %-11s %s\n", s.name, s.summary);
  std::fprintf(out,
               "\n  --seconds S       simulated seconds of input (default 10)\n"
               "  --seed N          scene seed (default 1)\n"
               "  --scene FILE      scene file (default: atrium)\n"
               "  --repetitions N   timing repetitions, medians reported (default 3)\n");
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h") {
    usage(stdout);
    return 0;
  }
  BenchOptions options;
  options.scene = default_scene_path("atrium");
  try {
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      if (i + 1 >= argc) throw std::invalid_argument("missing value after '" + arg + "'");
      const std::string value = argv[++i];
      if (arg == "--seconds") {
        options.seconds = std::stod(value);
        if (!(options.seconds > 0.0)) throw std::invalid_argument("--seconds must be positive");
      } else if (arg == "--seed") {
        options.seed = std::stoull(value);
      } else if (arg == "--scene") {
        options.scene = value;
      } else if (arg == "--repetitions") {
        options.repetitions = std::stoi(value);
        if (options.repetitions < 1) throw std::invalid_argument("--repetitions must be at least 1");
      } else {
        throw std::invalid_argument("unexpected argument '" + arg + "'");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench: %s\n\n", e.what());
    usage(stderr);
    return 2;
  }
  for (const Stage& s : kStages) {
    if (name == s.name) return s.run(options);
  }
  std::fprintf(stderr, "motl bench: unknown stage '%s'\n\n", name.c_str());
  usage(stderr);
  return 2;
}

}  // namespace motl::tools
