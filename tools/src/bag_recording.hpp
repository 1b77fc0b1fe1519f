#pragma once
// A ROS1 bag's VLP-16 packets, odometry, 2D LiDAR scans and depth images as a recording directory
// (vlp16.pcap, odom.csv, laser_scans.bin, depth_frames.bin) that `motl run`, `motl eval` and `motl replay` read (`motl bag
// import`, `motl run --bag`).

#include <cstdint>
#include <string>
#include <vector>

#include "motl/daemon/config.hpp"
#include "motl/drivers/ros_bag.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace motl::tools {

struct BagTopics {
  std::string vlp16 = rosbag_io::kDefaultVlp16Topic;
  std::string points = rosbag_io::kDefaultPointsTopic;  // used when the bag has no VelodyneScan
  std::string odometry = rosbag_io::kDefaultOdometryTopic;
  std::string laser_scan = rosbag_io::kDefaultLaserScanTopic;
  std::string depth = rosbag_io::kDefaultDepthTopic;
  std::string camera_info = rosbag_io::kDefaultCameraInfoTopic;
  std::string tf = rosbag_io::kDefaultTfTopic;
  std::string tf_static = rosbag_io::kDefaultTfStaticTopic;
  bool vlp16_required = false;     // named by the user: the bag's points are not used instead
  bool points_required = false;    // named by the user: its points, even when it has packets
  bool odometry_required = false;  // named by the user: its absence is an error, not "no odometry"
  bool laser_scan_required = false;
  bool depth_required = false;
};

// The --*-topic options of a command that reads bags (motl run, eval, replay, bag import), each
// needing `bag_option` when given; topics() after parsing: the topic named on the command line,
// else the configuration's (bag.*_topic), else the paper's; a topic named on the command line or
// in the configuration must be in the bag.
class BagTopicOptions {
 public:
  void add(CLI::App& app, CLI::Option* bag_option);
  BagTopics topics(const daemon::BagConfig& config = {}) const;

 private:
  BagTopics topics_;
  CLI::Option* camera_info_ = nullptr;
  CLI::Option* vlp16_ = nullptr;
  CLI::Option* points_ = nullptr;
  CLI::Option* odometry_ = nullptr;
  CLI::Option* laser_scan_ = nullptr;
  CLI::Option* depth_ = nullptr;
};

struct BagImport {
  std::uint64_t packets = 0, scans = 0, odometry = 0, laser_scans = 0, depth_frames = 0;
  bool from_points = false;  // the VLP-16 from PointCloud2 (revolutions.bin; `scans` revolutions), not packets
  bool with_odometry = false, with_laser_scans = false, with_depth = false;
  bool odometry_from_tf = false;    // no Odometry topic: odom -> base_link on /tf
  // Messages whose header stamp is earlier than one before them on their topic (kept, in bag order).
  std::uint64_t out_of_order_packets = 0, out_of_order_odometry = 0, out_of_order_scans = 0, out_of_order_depth = 0;
  std::vector<std::string> mounts;  // the sensors whose mounts came from the bag's tf (mounts.yaml)
};

// Checks the topics before writing anything; throws rosbag_io::BagError (bag, topic, what was
// found) or std::runtime_error (I/O). Progress on stderr unless `quiet`.
BagImport import_bag(const std::string& bag, const std::string& dir, const BagTopics& topics, bool quiet);

// One line for the user: what came from where into where.
std::string describe(const BagImport& import, const std::string& bag, const BagTopics& topics, const std::string& dir);

struct BagExport {
  std::uint64_t packets = 0, scans = 0, odometry = 0, laser_scans = 0, depth_frames = 0, transforms = 0;
  bool as_points = false;  // `packets` points in `scans` PointCloud2s
};

// A recording directory as a bag at `out` (written as OUT.tmp, renamed when complete): its VLP-16
// data packets (one VelodyneScan per 76), odometry, 2D LiDAR scans (hokuyo.scip decoded as motld
// would, or laser_scans.bin) and depth frames (xtion.oni on the host timeline, or
// depth_frames.bin) on `topics`; `as_points`: the VLP-16 as one PointCloud2 a revolution, as
// MOTL decodes it, instead of packets. Throws std::runtime_error (rosbag_io::BagError for the bag).
BagExport export_recording(const std::string& dir, const std::string& out, const BagTopics& topics,
                           rosbag_io::Compression compression, bool quiet, bool as_points = false);
std::string describe(const BagExport& r, const std::string& dir, const BagTopics& topics, const std::string& out);

// "none", "lz4", "bz2" (std::invalid_argument otherwise).
rosbag_io::Compression compression_from_name(const std::string& name);

}  // namespace motl::tools
