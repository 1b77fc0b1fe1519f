// `motl run --recording DIR|--bag FILE --out DIR [--deterministic]`: the learning loop on a
// recording.

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <memory>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <optional>
#include <string>
#include <vector>

#include "bag_recording.hpp"
#include "motl/daemon/perception_stages.hpp"
#include "motl/drivers/ros_bag.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/daemon/config.hpp"
#include "run_report.hpp"

namespace motl::tools {

namespace {

constexpr const char* kDescription =
    "Runs motld's learning loop (3D detection, tracking, labelling, batch incremental training) on a\n"
    "recording directory (vlp16.pcap, and odom.csv and vlp16_hits.bin when present) or a ROS1 bag\n"
    "(--bag: its VLP-16 packets, odometry and laser scans, imported into OUT/bag-recording first) as fast as the\n"
    "machine allows, with a progress bar. A simulated recording's own sensor mount (scene.yaml) is used\n"
    "unless the configuration sets detection.sensor_*. Writes to --out: model-<i>.bin for every iteration,\n"
    "model.bin (the last), samples.bin (the learner's state) and iterations.csv (training-set size,\n"
    "wrong labels against the ground truth when the recording has it, stability) and timing.csv\n"
    "(training time per iteration).";

// The tracker's tracks as bayes_people_tracker publishes them (PoseArray and MarkerArray, odom
// frame), each coloured by the sensor that last saw it.
void write_tracks(rosbag_io::BagWriter& bag, const Tracker& tracker) {
  std::vector<std::pair<double, double>> positions;
  std::vector<double> headings;
  std::vector<rosbag_io::TrackMarker> markers;
  for (const TrackState& t : tracker.track_states()) {
    positions.emplace_back(t.position_odom_m.x(), t.position_odom_m.y());
    headings.push_back(std::atan2(t.velocity_odom_mps.y(), t.velocity_odom_mps.x()));
    rosbag_io::TrackMarker m;
    m.id = t.id;
    m.x_m = t.position_odom_m.x();
    m.y_m = t.position_odom_m.y();
    m.vx_mps = t.velocity_odom_mps.x();
    m.vy_mps = t.velocity_odom_mps.y();
    switch (t.last_detector) {
      case DetectorId::kLidar3d: m.r = 0.2f, m.g = 0.8f, m.b = 0.2f; break;
      case DetectorId::kLegs2d: m.r = 0.2f, m.g = 0.4f, m.b = 1.0f; break;
      default: m.r = 1.0f, m.g = 0.6f, m.b = 0.1f; break;
    }
    std::string seen_by;  // "17 lidar3d,legs2d"
    for (std::size_t d = 0; d < kDetectorCount; ++d)
      if (t.updates_by_detector[d] > 0) seen_by += (seen_by.empty() ? "" : ",") + std::string(to_string(static_cast<DetectorId>(d)));
    m.text = std::to_string(t.id) + " " + seen_by;
    markers.push_back(std::move(m));
  }
  const char* frame = tracker.uses_odometry() ? "odom" : "base_link";
  bag.write_pose_array(rosbag_io::kDefaultTrackPosesTopic, tracker.time_ns(), frame, positions, headings);
  bag.write_track_markers(rosbag_io::kDefaultTrackMarkersTopic, tracker.time_ns(), frame, markers);
}

// One row per track: the states of tracks_json, flat (the same frame names).
void write_tracks_csv(std::ostream& out, const Tracker& tracker, std::int64_t model_iteration) {
  const char* frame = tracker.uses_odometry() ? "odom" : "robot";
  char row[512];
  for (const TrackState& t : tracker.track_states()) {
    std::snprintf(row, sizeof row, "%lld,%llu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%lld,%llu,%llu,%llu\n",
                  static_cast<long long>(t.stamp_ns), static_cast<unsigned long long>(t.id), t.position_odom_m.x(),
                  t.position_odom_m.y(), t.velocity_odom_mps.x(), t.velocity_odom_mps.y(), t.position_robot_m.x(),
                  t.position_robot_m.y(), frame, static_cast<long long>(model_iteration),
                  static_cast<unsigned long long>(t.updates_by_detector[0]),
                  static_cast<unsigned long long>(t.updates_by_detector[1]),
                  static_cast<unsigned long long>(t.updates_by_detector[2]));
    out << row;
  }
}

}  // namespace

int cmd_run(int argc, char** argv) {
  std::string recording, bag, out, mode, config_file;
  std::vector<std::string> overrides;
  BagTopicOptions topic_options;
  bool deterministic = false, no_odometry = false, quiet = false;
  CLI::App app(kDescription, "motl run");
  CLI::Option* recording_option =
      app.add_option("--recording", recording, "recording directory")->check(CLI::ExistingDirectory);
  CLI::Option* bag_option = app.add_option("--bag", bag, "a ROS1 bag (imported into OUT/bag-recording first; README \"ROS1 bags\")")
                                ->check(CLI::ExistingFile)
                                ->excludes(recording_option);
  topic_options.add(app, bag_option);
  app.add_option("--out", out, "output directory")->required();
  app.add_flag("--deterministic", deterministic,
               "train synchronously at each iteration boundary: two runs give identical models (otherwise "
               "training runs in the background, as in motld)");
  app.add_option("--mode", mode,
                 "labels.mode: 3d-only (default), 3d+2d (the recording's hokuyo.scip through the leg detector, "
                 "legs.model), 3d+rgbd (the recording's xtion.oni through the upper-body detector, "
                 "upper_body.template_file), all (both)");
  app.add_flag("--no-odometry", no_odometry, "ignore the odometry: track in the robot frame");
  app.add_option("--config", config_file, "motld configuration (the same keys; README)")->check(CLI::ExistingFile);
  app.add_option("--set", overrides, "override one key, e.g. --set learner.max_iterations=7 (repeatable)");
  app.add_flag("--quiet", quiet, "no progress bar");
  std::string tracks_file;
  bool with_detections = false;
  CLI::Option* tracks_option =
      app.add_option("--tracks", tracks_file,
                     "write motld's output messages as JSON Lines (README \"Output\", schema "
                     "config/schema/motld-output.schema.json): the tracks after every tracked frame, for pandas "
                     "and the like");
  std::string tracks_csv_file;
  app.add_option("--tracks-csv", tracks_csv_file,
                 "write every track after every tracked frame as one CSV row (stamp_ns, track_id, x_m, y_m, vx_mps, "
                 "vy_mps in the odom frame, x_robot_m, y_robot_m, frame, model_iteration, updates per detector), "
                 "for pandas.read_csv");
  std::string tracks_bag;
  CLI::Option* tracks_bag_option = app.add_option(
      "--tracks-bag", tracks_bag,
      "write the tracks as a ROS1 bag, as bayes_people_tracker publishes them: geometry_msgs/PoseArray on "
      "/people_tracker/pose_array and visualization_msgs/MarkerArray on /people_tracker/marker_array (odom frame), "
      "for rosbag play, rqt_bag and RViz");
  app.add_flag("--detections", with_detections,
               "also every detection frame (3D, legs, upper bodies): in --tracks as detection messages, in --tracks-bag "
               "as a PoseArray per detector on /motl/detections/DETECTOR (base_link)");
  try {
    app.parse(argc, argv);
    if (recording.empty() && bag.empty()) throw CLI::RequiredError("--recording or --bag");
    if (with_detections && tracks_option->count() == 0 && tracks_bag_option->count() == 0)
      throw CLI::RequiresError("--detections", "--tracks or --tracks-bag");
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  if (!mode.empty()) overrides.push_back("labels.mode=" + mode);
  const std::optional<daemon::DaemonConfig> loaded =
      command_config("run", config_file.empty() ? std::nullopt : std::optional<std::string>(config_file), overrides);
  if (!loaded) return 2;
  const daemon::DaemonConfig& config = *loaded;
  if (!bag.empty()) {
    const BagTopics topics = topic_options.topics(config.bag);
    recording = (std::filesystem::path(out) / "bag-recording").string();
    const BagImport imported = import_bag(bag, recording, topics, quiet);
    if (!quiet) std::fprintf(stderr, "motl run: %s\n", describe(imported, bag, topics, recording).c_str());
  }

  init_libsvm();
  OfflineRunOptions options;
  options.perception = daemon::perception_options(config);
  if (use_recording_mount(recording, config, options.perception) && !quiet)
    std::fprintf(stderr, "motl run: sensor mounts from %s/%s\n", recording.c_str(),
                 std::filesystem::exists(std::filesystem::path(recording) / "scene.yaml") ? "scene.yaml" : "mounts.yaml");
  options.deterministic = deterministic;
  options.use_odometry = !no_odometry;
  options.out_dir = out;
  options.progress = !quiet;
  std::filesystem::create_directories(out);
  // The messages go to FILE.tmp, renamed when the run is complete.
  std::ofstream tracks;
  std::unique_ptr<rosbag_io::BagWriter> bag_out;
  std::ofstream tracks_csv;
  if (!tracks_csv_file.empty()) {
    tracks_csv.open(tracks_csv_file + ".tmp", std::ios::binary | std::ios::trunc);
    if (!tracks_csv) throw std::runtime_error(tracks_csv_file + ".tmp: cannot create");
    tracks_csv << "stamp_ns,track_id,x_m,y_m,vx_mps,vy_mps,x_robot_m,y_robot_m,frame,model_iteration,"
                  "updates_lidar3d,updates_legs2d,updates_upper_body_rgbd\n";
  }
  if (!tracks_file.empty()) {
    tracks.open(tracks_file + ".tmp", std::ios::binary | std::ios::trunc);
    if (!tracks) throw std::runtime_error(tracks_file + ".tmp: cannot create");
  }
  if (!tracks_bag.empty()) bag_out = std::make_unique<rosbag_io::BagWriter>(tracks_bag + ".tmp");
  if (tracks || bag_out || tracks_csv) {
    options.on_tracks = [&](const Tracker& tracker, std::int64_t model_iteration) {
      if (tracks) tracks << daemon::tracks_json(tracker, model_iteration) << '\n';
      if (bag_out) write_tracks(*bag_out, tracker);
      if (tracks_csv) write_tracks_csv(tracks_csv, tracker, model_iteration);
    };
  }
  if (with_detections) {
    options.on_detections = [&](const DetectionFrame& frame, std::int64_t model_iteration) {
      if (tracks) tracks << daemon::detections_json(frame, model_iteration) << '\n';
      if (!bag_out) return;
      std::vector<std::pair<double, double>> positions;
      for (const Detection& d : frame.detections) positions.emplace_back(d.position_m.x(), d.position_m.y());
      bag_out->write_pose_array(std::string("/motl/detections/") + to_string(frame.detector), frame.stamp_ns,
                                "base_link", positions);
    };
  }
  const auto started = std::chrono::steady_clock::now();
  const OfflineRunResult result = run_recording(recording, options);
  if (!tracks_file.empty()) {
    tracks.close();
    if (!tracks) throw std::runtime_error(tracks_file + ".tmp: write failed");
    std::filesystem::rename(tracks_file + ".tmp", tracks_file);
  }
  if (!tracks_csv_file.empty()) {
    tracks_csv.close();
    if (!tracks_csv) throw std::runtime_error(tracks_csv_file + ".tmp: write failed");
    std::filesystem::rename(tracks_csv_file + ".tmp", tracks_csv_file);
  }
  if (bag_out) {
    bag_out->close();
    std::filesystem::rename(tracks_bag + ".tmp", tracks_bag);
  }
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
