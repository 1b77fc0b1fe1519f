#pragma once
// ROS1 bags (rosbag format 2.0) as robots record them: the VLP-16 as raw velodyne_msgs/VelodyneScan
// packets and the base's nav_msgs/Odometry, read and written with Debian's rosbag_storage. The
// one module that sees ROS types: everything here speaks MOTL's own (a packet's 1206 bytes and
// its receive stamp, Odometry), so the packets go through MOTL's own VLP-16 codec exactly as if
// they had come over UDP.
//
// Errors (a missing, truncated or unindexed bag, a topic that is absent or of another type) throw
// BagError with the bag's path, the topic and what was found. Thread-compatible.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "motl/core/laser_scan.hpp"
#include "motl/core/odometry.hpp"
#include "motl/core/time.hpp"

namespace motl::rosbag_io {

// The paper's topics (its launch files; ROS velodyne_driver and the robot base's defaults).
inline constexpr const char* kDefaultVlp16Topic = "/velodyne_packets";
inline constexpr const char* kDefaultOdometryTopic = "/odom";
inline constexpr const char* kDefaultLaserScanTopic = "/scan";
inline constexpr const char* kVelodyneScanType = "velodyne_msgs/VelodyneScan";
inline constexpr const char* kVelodyneScanMd5 = "50804fc9533a0e579e6322c04ae70566";
inline constexpr const char* kOdometryType = "nav_msgs/Odometry";
inline constexpr const char* kOdometryMd5 = "cd5e73d190d741a2f92e81eda573aca7";
inline constexpr const char* kLaserScanType = "sensor_msgs/LaserScan";
inline constexpr const char* kLaserScanMd5 = "90c7ef2dc6895d81024acba2ac42f369";
inline constexpr std::size_t kVlp16PacketBytes = 1206;
// The ROS velodyne driver publishes one VelodyneScan a revolution: ceil(754 packets/s / 10 Hz).
inline constexpr std::size_t kPacketsPerScan = 76;

class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Vlp16Packet {
  TimeNs stamp_ns = 0;  // VelodynePacket.stamp: when the driver received it
  std::array<std::uint8_t, kVlp16PacketBytes> bytes{};
};

struct TopicInfo {
  std::string topic, type, md5;
  std::uint64_t messages = 0;
};

class BagReader {
 public:
  explicit BagReader(const std::string& path);  // throws BagError
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  std::vector<TopicInfo> topics() const;
  bool has_topic(const std::string& topic) const;
  // Throws BagError (naming what the bag has) unless `topic` is there with `type` (and `md5`
  // when given): what read_* check first, for a caller that checks every topic before it writes.
  void check_topic(const std::string& topic, const std::string& type, const char* md5 = nullptr) const;
  // Every packet of every VelodyneScan on `topic`, in bag time order. Throws BagError when the
  // topic is absent, of another type, or a message does not parse (the message's index named).
  // Returns the number of scans.
  std::uint64_t read_vlp16(const std::string& topic, const std::function<void(const Vlp16Packet&)>& sink) const;
  // Every Odometry on `topic` (header stamps; velocities from the twist, robot frame).
  std::uint64_t read_odometry(const std::string& topic, const std::function<void(const Odometry&)>& sink) const;
  // Every LaserScan on `topic`: the header stamp is the first ray's time (ROS), time_increment
  // the time between rays; a range outside [range_min, range_max] or not finite is NaN.
  std::uint64_t read_laser_scans(const std::string& topic, const std::function<void(const LaserScan&)>& sink) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class BagWriter {
 public:
  explicit BagWriter(const std::string& path);  // throws BagError
  ~BagWriter();                                 // closes
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // One VelodyneScan (as the ROS driver publishes one per revolution), stamped with its last
  // packet's stamp in the header and the bag.
  void write_vlp16_scan(const std::string& topic, const std::vector<Vlp16Packet>& packets, const std::string& frame_id);
  void write_odometry(const std::string& topic, const Odometry& odometry, const std::string& frame_id,
                      const std::string& child_frame_id);
  // A sensor_msgs/LaserScan (NaN ranges stay NaN; scan_time from the steps' period).
  void write_laser_scan(const std::string& topic, const LaserScan& scan, const std::string& frame_id);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::rosbag_io
