// `motl bag info|import|export`: ROS1 bags in and out. A bag's VLP-16 packets and odometry become
// a recording directory (vlp16.pcap, odom.csv) that `motl run`, `motl eval` and `motl replay`
// read; a recording becomes a bag with the topics and types robots record.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bag_recording.hpp"
#include "commands.hpp"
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

int export_recording(const std::string& dir, const std::string& out, const std::string& vlp16_topic,
                     const std::string& odom_topic, const std::string& scan_topic) {
  const fs::path pcap_path = fs::path(dir) / "vlp16.pcap";
  if (!fs::exists(pcap_path)) throw std::runtime_error(pcap_path.string() + ": missing (not a recording directory?)");
  const std::vector<Odometry> odometry = read_odometry_csv(fs::path(dir) / "odom.csv");
  const std::string tmp = out + ".tmp";
  std::uint64_t packets = 0, scans = 0, laser_scans = 0;
  {
    BagWriter bag(tmp);
    PcapSource source(PcapSourceOptions{pcap_path.string(), {vlp16::kDefaultDataPort}});
    std::vector<Vlp16Packet> scan;
    std::size_t next_odometry = 0;
    const auto flush = [&] {
      // Odometry up to the scan's stamp goes first: the bag stays in time order.
      while (next_odometry < odometry.size() && odometry[next_odometry].stamp_ns <= scan.back().stamp_ns)
        bag.write_odometry(odom_topic, odometry[next_odometry++], "odom", "base_link");
      bag.write_vlp16_scan(vlp16_topic, scan, "velodyne");
      ++scans;
      scan.clear();
    };
    Datagram d;
    while (source.read(d, std::chrono::milliseconds(0)) == ReadResult::kDatagram) {
      if (d.size != rosbag_io::kVlp16PacketBytes) continue;  // position packets: not in VelodyneScan
      Vlp16Packet p;
      p.stamp_ns = d.host_stamp_ns;
      std::copy(d.bytes.begin(), d.bytes.begin() + static_cast<std::ptrdiff_t>(d.size), p.bytes.begin());
      scan.push_back(p);
      ++packets;
      if (scan.size() == rosbag_io::kPacketsPerScan) flush();
    }
    if (!scan.empty()) flush();
    for (; next_odometry < odometry.size(); ++next_odometry)
      bag.write_odometry(odom_topic, odometry[next_odometry], "odom", "base_link");
    // The 2D LiDAR's scans as the recording has them (hokuyo.scip decoded as motld would).
    if (RecordedScans::exists(dir)) {
      RecordedScans recorded(dir);
      LaserScan laser;
      while (recorded.next(laser)) {
        bag.write_laser_scan(scan_topic, laser, "laser");
        ++laser_scans;
      }
    }
    bag.close();
  }
  fs::rename(tmp, out);
  std::printf("%s: %llu VLP-16 packets in %llu scans on %s, %zu odometry messages on %s, %llu laser scans on %s -> %s\n",
              dir.c_str(), static_cast<unsigned long long>(packets), static_cast<unsigned long long>(scans),
              vlp16_topic.c_str(), odometry.size(), odom_topic.c_str(), static_cast<unsigned long long>(laser_scans),
              scan_topic.c_str(), out.c_str());
  return 0;
}

}  // namespace

int cmd_bag(int argc, char** argv) {
  CLI::App app("ROS1 bags in and out of MOTL (rosbag format 2.0, read and written with Debian's rosbag_storage).",
               "motl bag");
  app.require_subcommand(1);
  std::string bag, out, dir;
  std::string vlp16_topic = rosbag_io::kDefaultVlp16Topic, odom_topic = rosbag_io::kDefaultOdometryTopic;
  std::string scan_topic = rosbag_io::kDefaultLaserScanTopic;
  bool quiet = false;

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
  import_cmd->add_option("--vlp16-topic", vlp16_topic, "VelodyneScan topic")->capture_default_str();
  CLI::Option* odom_import =
      import_cmd->add_option("--odom-topic", odom_topic, "Odometry topic (default: used when the bag has it)")
          ->capture_default_str();
  CLI::Option* scan_import =
      import_cmd->add_option("--scan-topic", scan_topic, "LaserScan topic, into laser_scans.bin (default: used when "
                                                         "the bag has it)")
          ->capture_default_str();
  import_cmd->add_flag("--quiet", quiet, "no progress on stderr");

  CLI::App* export_cmd = app.add_subcommand(
      "export", "write a recording directory's VLP-16 data packets (one VelodyneScan per 76 packets, as the ROS "
                "driver publishes a revolution) and odometry as a bag");
  export_cmd->add_option("dir", dir, "recording directory")->required()->check(CLI::ExistingDirectory);
  export_cmd->add_option("--out", out, "bag to write (through FILE.tmp and a rename)")->required();
  export_cmd->add_option("--vlp16-topic", vlp16_topic, "VelodyneScan topic")->capture_default_str();
  export_cmd->add_option("--odom-topic", odom_topic, "Odometry topic")->capture_default_str();
  export_cmd->add_option("--scan-topic", scan_topic, "LaserScan topic (when the recording has hokuyo.scip)")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (info_cmd->parsed()) return info(bag);
  if (import_cmd->parsed()) {
    const BagTopics topics{vlp16_topic, odom_topic, scan_topic, odom_import->count() > 0, scan_import->count() > 0};
    std::printf("%s\n", describe(import_bag(bag, out, topics, quiet), bag, topics, out).c_str());
    return 0;
  }
  return export_recording(dir, out, vlp16_topic, odom_topic, scan_topic);
}

}  // namespace motl::tools
