#pragma once
// A ROS1 bag's VLP-16 packets, odometry and 2D LiDAR scans as a recording directory (vlp16.pcap,
// odom.csv, laser_scans.bin) that `motl run`, `motl eval` and `motl replay` read (`motl bag
// import`, `motl run --bag`).

#include <cstdint>
#include <string>

#include "motl/drivers/ros_bag.hpp"

namespace motl::tools {

struct BagTopics {
  std::string vlp16 = rosbag_io::kDefaultVlp16Topic;
  std::string odometry = rosbag_io::kDefaultOdometryTopic;
  std::string laser_scan = rosbag_io::kDefaultLaserScanTopic;
  bool odometry_required = false;  // named by the user: its absence is an error, not "no odometry"
  bool laser_scan_required = false;
};

struct BagImport {
  std::uint64_t packets = 0, scans = 0, odometry = 0, laser_scans = 0;
  bool with_odometry = false, with_laser_scans = false;
};

// Checks the topics before writing anything; throws rosbag_io::BagError (bag, topic, what was
// found) or std::runtime_error (I/O). Progress on stderr unless `quiet`.
BagImport import_bag(const std::string& bag, const std::string& dir, const BagTopics& topics, bool quiet);

// One line for the user: what came from where into where.
std::string describe(const BagImport& import, const std::string& bag, const BagTopics& topics, const std::string& dir);

}  // namespace motl::tools
