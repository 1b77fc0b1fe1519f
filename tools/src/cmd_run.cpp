// `motl run --recording DIR --out DIR [--deterministic]`: the learning loop on a recording.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/daemon/config.hpp"
#include "run_report.hpp"

namespace motl::tools {

namespace {

constexpr const char* kUsage =
    "usage: motl run --recording DIR --out DIR [--deterministic] [--mode MODE] [--no-odometry]\n"
    "                [--config FILE] [--set KEY=VALUE]... [--quiet]\n"
    "\n"
    "Runs motld's learning loop (3D detection, tracking, labelling, batch incremental training) on a\n"
    "recording directory (vlp16.pcap, and odom.csv and vlp16_hits.bin when present) as fast as the\n"
    "machine allows, with a progress bar. A simulated recording's own sensor mount (scene.yaml) is used\n"
    "unless the configuration sets detection.sensor_*. Writes to --out: model-<i>.bin for every iteration,\n"
    "model.bin (the last), samples.bin (the learner's state) and iterations.csv (training-set size,\n"
    "wrong labels against the ground truth when the recording has it, stability) and timing.csv\n"
    "(training time per iteration).\n"
    "\n"
    "  --deterministic     train synchronously at each iteration boundary: two runs give identical\n"
    "                      models (otherwise training runs in the background, as in motld)\n"
    "  --mode MODE         labels.mode: 3d-only (default), 3d+2d (the recording's hokuyo.scip through\n"
    "                      the leg detector, legs.model), 3d+rgbd (the\n"
    "                      recording's xtion.oni through the upper-body detector,\n"
    "                      upper_body.template_file), all (both)\n"
    "  --no-odometry       ignore odom.csv: track in the robot frame\n"
    "  --config FILE       motld configuration (the same keys; README)\n"
    "  --set KEY=VALUE     override one key, e.g. --set learner.max_iterations=7\n"
    "  --quiet             no progress bar\n";

}  // namespace

int cmd_run(int argc, char** argv) {
  std::string recording, out;
  bool deterministic = false, odometry = true, quiet = false;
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
      if (arg == "--deterministic") {
        deterministic = true;
      } else if (arg == "--no-odometry") {
        odometry = false;
      } else if (arg == "--quiet") {
        quiet = true;
      } else if ((arg == "--recording" || arg == "--out" || arg == "--mode") && i + 1 < argc) {
        const std::string value = argv[++i];
        if (arg == "--recording") recording = value;
        if (arg == "--out") out = value;
        if (arg == "--mode") config_args.overrides.push_back("labels.mode=" + value);
      } else {
        throw std::invalid_argument("unexpected argument '" + arg + "'");
      }
    }
    if (recording.empty()) throw std::invalid_argument("--recording DIR is required");
    if (out.empty()) throw std::invalid_argument("--out DIR is required");
    config = daemon::load_config(config_args.file, config_args.overrides);
  } catch (const daemon::ConfigError& e) {
    std::fprintf(stderr, "motl run: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl run: %s\n\n%s", e.what(), kUsage);
    return 2;
  }

  init_libsvm();
  OfflineRunOptions options;
  options.perception = daemon::perception_options(config);
  if (use_recording_mount(recording, config, options.perception) && !quiet)
    std::fprintf(stderr, "motl run: sensor mount from %s/scene.yaml\n", recording.c_str());
  options.deterministic = deterministic;
  options.use_odometry = odometry;
  options.out_dir = out;
  options.progress = !quiet;
  std::filesystem::create_directories(out);
  const auto started = std::chrono::steady_clock::now();
  const OfflineRunResult result = run_recording(recording, options);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  {
    std::ofstream csv(std::filesystem::path(out) / "iterations.csv");
    csv << iterations_csv(result);
    if (!csv) throw std::runtime_error(out + "/iterations.csv: write failed");
    std::ofstream timing(std::filesystem::path(out) / "timing.csv");
    timing << timing_csv(result);
    if (!timing) throw std::runtime_error(out + "/timing.csv: write failed");
  }
  std::printf("motl run: %llu revolutions, %llu trajectories (%llu human), samples +%llu -%llu, %u iterations%s, "
              "%.1f s wall\n",
              static_cast<unsigned long long>(result.revolutions), static_cast<unsigned long long>(result.trajectories),
              static_cast<unsigned long long>(result.human_trajectories),
              static_cast<unsigned long long>(result.positives_seen),
              static_cast<unsigned long long>(result.negatives_seen), result.final_iteration,
              result.halted ? " (halted)" : "", wall_s);
  if (result.leg_scans > 0)
    std::printf("motl run: %llu Hokuyo scans, %llu leg detections (people)\n",
                static_cast<unsigned long long>(result.leg_scans),
                static_cast<unsigned long long>(result.leg_detections));
  if (result.depth_frames > 0)
    std::printf("motl run: %llu Xtion depth frames, %llu upper-body detections (people)\n",
                static_cast<unsigned long long>(result.depth_frames),
                static_cast<unsigned long long>(result.upper_body_detections));
  if (!result.iterations.empty()) std::fputs(iterations_csv(result).c_str(), stdout);
  if (!result.iterations.empty()) std::fputs(timing_csv(result).c_str(), stdout);
  return 0;
}

}  // namespace motl::tools
