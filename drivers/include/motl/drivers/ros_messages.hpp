#pragma once
// ROS1 messages as serialized bytes (the ROS wire format: little-endian, uint32 lengths before
// strings and arrays) decoded into MOTL's types: the messages BagReader (ros_bag.hpp) reads
// without ROS's C++ classes, velodyne_msgs/VelodyneScan, sensor_msgs/LaserScan, CameraInfo, Image
// (depth) and PointCloud2, and tf2_msgs/TFMessage. Pure functions of the bytes, with no ROS
// library: a message that does not parse or does not make sense throws BagError saying what is
// wrong (what a bag's reader then names with the bag, the topic and the message). Fuzzed by
// fuzz_ros_messages.

#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "motl/core/depth_image.hpp"
#include "motl/core/laser_scan.hpp"
#include "motl/core/lidar_point.hpp"
#include "motl/core/time.hpp"

namespace motl::rosbag_io {

class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kVlp16PacketBytes = 1206;

struct Vlp16Packet {
  TimeNs stamp_ns = 0;  // VelodynePacket.stamp: when the driver received it
  std::array<std::uint8_t, kVlp16PacketBytes> bytes{};
};

// One geometry_msgs/TransformStamped: p_parent = T · p_child.
struct Transform {
  TimeNs stamp_ns = 0;
  std::string parent, child;
  double x = 0.0, y = 0.0, z = 0.0;
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;
};

// What a depth image needs of a sensor_msgs/CameraInfo.
struct CameraInfo {
  TimeNs stamp_ns = 0;
  std::uint32_t width = 0, height = 0;
  CameraIntrinsics k;  // from K; fx and fy positive, all four finite
};

// Every packet of a VelodyneScan, in its order.
void decode_velodyne_scan(const std::vector<std::uint8_t>& bytes, const std::function<void(const Vlp16Packet&)>& sink);
// A LaserScan: the header stamp is the first ray's time, time_increment the time between rays;
// a range outside [range_min, range_max] or not finite is NaN. Overwrites every field of `scan`.
void decode_laser_scan(const std::vector<std::uint8_t>& bytes, LaserScan& scan);
CameraInfo decode_camera_info(const std::vector<std::uint8_t>& bytes);
// A depth Image (16UC1 or mono16 in millimetres, 32FC1 in metres, either byte order; a 32FC1
// value that is not finite, not positive or beyond 65.535 m is no data), up to 4096 x 4096:
// its sequence, stamp, size and pixels. frame.intrinsics is left as it was (CameraInfo's).
void decode_depth_image(const std::vector<std::uint8_t>& bytes, DepthImage& frame);
// A PointCloud2 as one revolution (ros_bag.hpp, BagReader::read_point_clouds, says which fields
// are used). Overwrites every field of `rev` but rev.index.
void decode_point_cloud(const std::vector<std::uint8_t>& bytes, Revolution& rev);
// Every transform of a TFMessage, in its order.
void decode_transforms(const std::vector<std::uint8_t>& bytes, const std::function<void(const Transform&)>& sink);
// The frame_id of a message that starts with a std_msgs/Header.
std::string decode_frame_id(const std::vector<std::uint8_t>& bytes);

}  // namespace motl::rosbag_io
