// `motl bag info|import|export`: ROS1 bags in and out. A bag's VLP-16 packets and odometry become
// a recording directory (vlp16.pcap, odom.csv) that `motl run`, `motl eval` and `motl replay`
// read; a recording becomes a bag with the topics and types robots record.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "bag_recording.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "motl/daemon/config.hpp"
#include "offline_run.hpp"
#include "recorded_scans.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/ros_bag.hpp"
#include "motl/drivers/vlp16_wire.hpp"
#include "motl/sim/recording.hpp"

namespace motl::tools {
namespace {

namespace fs = std::filesystem;
using rosbag_io::BagReader;
using rosbag_io::BagWriter;
using rosbag_io::Vlp16Packet;


int info(const std::string& bag) {
  BagReader reader(bag);
  std::printf("%-32s %-32s %-34s %s\n", "topic", "type", "md5", "messages");
  for (const rosbag_io::TopicInfo& t : reader.topics())
    std::printf("%-32s %-32s %-34s %llu\n", t.topic.c_str(), t.type.c_str(), t.md5.c_str(),
                static_cast<unsigned long long>(t.messages));
  return 0;
}

}  // namespace

int cmd_bag(int argc, char** argv) {
  CLI::App app("ROS1 bags in and out of MOTL (rosbag format 2.0, read and written with Debian's rosbag_storage).",
               "motl bag");
  app.require_subcommand(1);
  std::string bag, out, dir;
  BagTopics export_topics;
  std::string compression = "none";
  bool quiet = false, as_points = false;

  CLI::App* info_cmd = app.add_subcommand("info", "list a bag's topics, types, md5 sums and message counts");
  info_cmd->add_option("bag", bag, "the bag")->required()->check(CLI::ExistingFile);

  CLI::App* import_cmd = app.add_subcommand(
      "import",
      "write a bag's VLP-16 packets (velodyne_msgs/VelodyneScan), odometry (nav_msgs/Odometry) and 2D LiDAR scans "
      "(sensor_msgs/LaserScan) as a recording directory (vlp16.pcap, odom.csv, laser_scans.bin) for motl run, eval "
      "and replay");
  import_cmd->add_option("bag", bag, "the bag")->required()->check(CLI::ExistingFile);
  import_cmd->add_option("--out", out, "recording directory to write (created; its vlp16.pcap and odom.csv replaced)")
      ->required();
  BagTopicOptions import_topics;
  import_topics.add(*import_cmd, nullptr);
  std::optional<std::string> config_file;
  std::vector<std::string> overrides;
  import_cmd->add_option("--config", config_file, "motld configuration, for its bag.*_topic keys")->check(CLI::ExistingFile);
  import_cmd->add_option("--set", overrides, "override one key, e.g. --set bag.scan_topic=/base_scan (repeatable)");
  import_cmd->add_flag("--quiet", quiet, "no progress on stderr");

  CLI::App* export_cmd = app.add_subcommand(
      "export", "write a recording directory as a bag: its VLP-16 data packets (one VelodyneScan per 76 packets, as the "
                "ROS driver publishes a revolution), odometry, 2D LiDAR scans (LaserScan), depth frames (Image with "
                "CameraInfo)");
  export_cmd->add_option("dir", dir, "recording directory")->required()->check(CLI::ExistingDirectory);
  export_cmd->add_option("--out", out, "bag to write (through FILE.tmp and a rename)")->required();
  export_cmd->add_flag("--quiet", quiet, "no progress on stderr");
  export_cmd->add_flag("--as-points", as_points,
                       "the VLP-16 as sensor_msgs/PointCloud2 (one a revolution, fields x y z intensity ring time, as "
                       "velodyne_pointcloud publishes them) instead of raw packets");
  export_cmd->add_option("--points-topic", export_topics.points, "PointCloud2 topic (--as-points)")->capture_default_str();
  export_cmd->add_option("--vlp16-topic", export_topics.vlp16, "VelodyneScan topic")->capture_default_str();
  export_cmd->add_option("--odom-topic", export_topics.odometry, "Odometry topic")->capture_default_str();
  export_cmd->add_option("--scan-topic", export_topics.laser_scan, "LaserScan topic (when the recording has the 2D LiDAR)")
      ->capture_default_str();
  export_cmd->add_option("--depth-topic", export_topics.depth, "Image topic (16UC1, when the recording has depth frames)")
      ->capture_default_str();
  export_cmd->add_option("--camera-info-topic", export_topics.camera_info, "CameraInfo topic")->capture_default_str();
  export_cmd->add_option("--compression", compression, "the bag's chunks: none (as rosbag record writes them), lz4, bz2")
      ->check(CLI::IsMember({"none", "lz4", "bz2"}))
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  if (info_cmd->parsed()) return info(bag);
  if (import_cmd->parsed()) {
    daemon::DaemonConfig config;
    try {
      config = daemon::load_config(config_file, overrides);
    } catch (const daemon::ConfigError& e) {
      std::fprintf(stderr, "motl bag: configuration error: %s\n", e.what());
      return 2;
    }
    const BagTopics topics = import_topics.topics(config.bag);
    std::printf("%s\n", describe(import_bag(bag, out, topics, quiet), bag, topics, out).c_str());
    return 0;
  }
  const BagExport r = export_recording(dir, out, export_topics, compression_from_name(compression), quiet, as_points);
  std::printf("%s\n", describe(r, dir, export_topics, out).c_str());
  return 0;
}

}  // namespace motl::tools
