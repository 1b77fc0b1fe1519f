// `motl view --recording DIR|--bag FILE`: motld's live view for an offline run. Runs the learning
// loop on the recording (as `motl run` does), keeps one view frame per revolution, with the
// ground truth's people beside the detections when the recording has it, and serves the same
// page as motld, with a slider to scrub through the run.

#include <signal.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <charconv>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bag_recording.hpp"
#include "cluster_truth.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/daemon/config.hpp"
#include "motl/daemon/live_view.hpp"
#include "motl/daemon/status_server.hpp"
#include "offline_run.hpp"
#include "run_report.hpp"

namespace motl::tools {
namespace {

constexpr const char* kDescription =
    "Runs the learning loop on a recording directory or a ROS1 bag (as `motl run` does, with a progress bar)\n"
    "and serves motld's live view page for it on HTTP: every revolution's points, clusters with their\n"
    "classifier probability, each sensor's detections, the tracks with their trails and the label\n"
    "decisions, with the ground truth's people drawn beside them when the recording has vlp16_hits.bin.\n"
    "A slider scrubs through the run. Serves until Ctrl-C (or SIGTERM).";

// The people the truth saw in this revolution: the mean of the returns that hit each, in the
// odom frame of the tracker's pose.
std::vector<daemon::ViewTruth> truth_people(const LabelledRevolution& labelled, const Eigen::Isometry3f& sensor_to_robot,
                                            const Pose2d& robot) {
  std::vector<daemon::ViewTruth> out;
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  for (const VisiblePerson& p : visible_people(labelled)) {
    const Eigen::Vector3f centre = sensor_to_robot * (0.5f * (p.box.min_m + p.box.max_m));
    out.push_back({p.object_id, static_cast<float>(robot.x_m + c * centre.x() - s * centre.y()),
                   static_cast<float>(robot.y_m + s * centre.x() + c * centre.y())});
  }
  return out;
}

// Ctrl-C or SIGTERM: the run stops at the next revolution (its temporary directory removed), the
// serving ends.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }
struct Interrupted {};

// "i=17" -> 17; anything else throws std::out_of_range (the server answers 404).
std::size_t frame_index(std::string_view query, std::size_t frames) {
  if (query.substr(0, 2) != "i=") throw std::out_of_range("no frame index");
  std::size_t i = 0;
  const char* end = query.data() + query.size();
  const auto [at, ec] = std::from_chars(query.data() + 2, end, i);
  if (ec != std::errc() || at != end || i >= frames) throw std::out_of_range("no such frame");
  return i;
}

}  // namespace

int cmd_view(int argc, char** argv) {
  std::string recording, bag, mode, config_file, bind = "127.0.0.1", ready_file;
  std::vector<std::string> overrides;
  BagTopicOptions topic_options;
  bool deterministic = false, quiet = false;
  std::uint16_t port = 9469;
  std::size_t points = 2000, max_frames = 6000;
  CLI::App app(kDescription, "motl view");
  CLI::Option* recording_option =
      app.add_option("--recording", recording, "recording directory")->check(CLI::ExistingDirectory);
  CLI::Option* bag_option = app.add_option("--bag", bag, "a ROS1 bag (imported into a temporary recording first)")
                                ->check(CLI::ExistingFile)
                                ->excludes(recording_option);
  topic_options.add(app, bag_option);
  app.add_option("--mode", mode, "labels.mode: 3d-only (default), 3d+2d, 3d+rgbd, all (as motl run)");
  app.add_flag("--deterministic", deterministic, "train synchronously at each iteration boundary (as motl run)");
  app.add_option("--config", config_file, "motld configuration (the same keys; README)")->check(CLI::ExistingFile);
  app.add_option("--set", overrides, "override one key, e.g. --set learner.max_iterations=7 (repeatable)");
  app.add_option("--port", port, "HTTP port to serve the page on; 0 = a free one (printed)")->capture_default_str();
  app.add_option("--bind", bind, "address to serve on; keep it on localhost unless you mean it")->capture_default_str();
  app.add_option("--points", points, "VLP-16 points kept per revolution")->check(CLI::Range(100, 30000))->capture_default_str();
  app.add_option("--max-frames", max_frames,
                 "frames kept (memory: about 40 KB each); a longer run keeps every 2nd, 4th, ... revolution")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  app.add_option("--ready-file", ready_file, "write port=N to this file once serving (for scripts)");
  app.add_flag("--quiet", quiet, "no progress bar");
  try {
    app.parse(argc, argv);
    if (recording.empty() && bag.empty()) throw CLI::RequiredError("--recording or --bag");
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  if (!mode.empty()) overrides.push_back("labels.mode=" + mode);
  struct sigaction interrupt {};
  interrupt.sa_handler = on_interrupt;
  sigemptyset(&interrupt.sa_mask);
  sigaction(SIGINT, &interrupt, nullptr);
  sigaction(SIGTERM, &interrupt, nullptr);
  const std::optional<daemon::DaemonConfig> loaded =
      command_config("view", config_file.empty() ? std::nullopt : std::optional<std::string>(config_file), overrides);
  if (!loaded) return 2;
  const daemon::DaemonConfig& config = *loaded;
  // A temporary directory for the run's learner state (and a bag's recording), removed at the end.
  std::string pattern = (std::filesystem::temp_directory_path() / "motl-view-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot create a temporary directory");
  struct RemoveOnExit {
    std::filesystem::path dir;
    ~RemoveOnExit() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  } work{pattern};
  if (!bag.empty()) {
    recording = (work.dir / "recording").string();
    const BagTopics topics = topic_options.topics(config.bag);
    const BagImport result = import_bag(bag, recording, topics, quiet);
    if (!quiet) std::fprintf(stderr, "motl view: %s\n", describe(result, bag, topics, recording).c_str());
  }

  init_libsvm();
  OfflineRunOptions options;
  options.perception = daemon::perception_options(config);
  use_recording_mount(recording, config, options.perception);
  options.deterministic = deterministic;
  options.progress = !quiet;
  options.out_dir = work.dir / "run";
  const Eigen::Isometry3f sensor_to_robot = options.perception.detection.detection.height.sensor_to_robot;
  const LabelMode label_mode = daemon::parse_label_mode(config.labels.mode);
  const bool legs = uses_detector(label_mode, DetectorId::kLegs2d);
  const bool bodies = uses_detector(label_mode, DetectorId::kUpperBodyRgbd);
  daemon::ViewFrameBuilder builder(daemon::view_sensors(options.perception, legs, bodies));
  std::vector<std::string> frames;
  std::size_t frame_bytes = 0, stride = 1, revolution = 0;  // every stride-th revolution is kept
  options.on_detections = [&](const DetectionFrame& frame, std::int64_t) { builder.add_detections(frame); };
  options.on_revolution_tracked = [&](const LabelledRevolution& labelled, const Tracker& tracker,
                                      const std::vector<TrajectoryDiagnostics>& ended, std::int64_t model_iteration) {
    if (g_interrupted) throw Interrupted{};
    builder.add_trajectories(ended);
    if (revolution++ % stride != 0) return;
    builder.set_points(daemon::decimate_points(labelled.revolution.points, points, sensor_to_robot));
    daemon::ViewFrame frame = builder.build(tracker, model_iteration);
    frame.seq = revolution;  // offline: the revolution's number, from 1
    if (labelled.labelled()) {
      frame.has_truth = true;
      frame.truth = truth_people(labelled, sensor_to_robot, frame.robot);
    }
    frames.push_back(daemon::view_frame_json(frame));
    frame_bytes += frames.back().size();
    if (frames.size() < max_frames) return;
    // Full: keep every other frame from here on, and every other one kept so far.
    std::vector<std::string> kept;
    frame_bytes = 0;
    for (std::size_t i = 0; i < frames.size(); i += 2) {
      frame_bytes += frames[i].size();
      kept.push_back(std::move(frames[i]));
    }
    frames = std::move(kept);
    stride *= 2;
  };
  OfflineRunResult result;
  try {
    if (g_interrupted) throw Interrupted{};
    result = run_recording(recording, options);
  } catch (const Interrupted&) {
    std::fprintf(stderr, "%smotl view: interrupted\n", quiet ? "" : "\n");
    return 130;
  }
  if (frames.empty()) {
    std::fprintf(stderr, "motl view: %s has no revolutions\n", recording.c_str());
    return 1;
  }

  // What the page's learning panel shows for the whole run (the /status fields it reads).
  nlohmann::json status = {
      {"health", {{"state", "ok"}, {"problems", nlohmann::json::array()}}},
      {"perception",
       {{"learner",
         {{"model_iteration", result.final_iteration}, {"training", false}, {"positives_seen", result.positives_seen},
          {"negatives_seen", result.negatives_seen},
          {"stability", result.iterations.empty() ? 0.0 : result.iterations.back().stability}}},
        {"tracking", {{"trajectories", result.trajectories}, {"human_trajectories", result.human_trajectories}}}}}};
  const std::string info = nlohmann::json({{"offline", true},
                                           {"frames", frames.size()},
                                           {"name", std::filesystem::path(bag.empty() ? recording : bag).filename().string()},
                                           {"truth", result.has_truth},
                                           {"status", status}})
                               .dump();
  daemon::StatusServerOptions server_options;
  server_options.bind_address = bind;
  server_options.port = port;
  daemon::StatusServer::Endpoints endpoints;
  endpoints["/"] = daemon::view_page_endpoint();
  endpoints["/view/info"] = {"application/json", [&info] { return info; }};
  endpoints["/view/frame"] = {"application/json", nullptr, [&frames](std::string_view query) {
                                return frames[frame_index(query, frames.size())];
                              }};
  daemon::StatusServer server(server_options, [status_text = status.dump()] { return status_text; }, endpoints);
  server.start();
  std::printf("motl view: %zu frames (%.1f MB, one every %zu revolutions), %llu revolutions, model iteration %u%s; open http://%s:%u/ "
              "(Ctrl-C stops)\n",
              frames.size(), static_cast<double>(frame_bytes) / 1e6, stride,
              static_cast<unsigned long long>(result.revolutions),
              result.final_iteration, result.has_truth ? ", with the ground truth" : "", bind.c_str(),
              static_cast<unsigned>(server.port()));
  std::fflush(stdout);
  if (!ready_file.empty()) {
    const std::string tmp = ready_file + ".tmp";
    std::ofstream(tmp) << "port=" << server.port() << '\n';
    std::filesystem::rename(tmp, ready_file);
  }
  while (!g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop();
  if (!ready_file.empty()) std::filesystem::remove(ready_file);
  std::printf("motl view: stopped\n");
  return 0;
}

}  // namespace motl::tools
