#pragma once
// ROS1 bags (rosbag format 2.0) as robots record them: the VLP-16 as raw velodyne_msgs/VelodyneScan
// packets, the base's nav_msgs/Odometry, the 2D LiDAR's sensor_msgs/LaserScan, the depth camera's
// sensor_msgs/Image with its CameraInfo and tf2_msgs/TFMessage (tf, tf_static), read and written
// with Debian's rosbag_storage. The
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

#include "motl/core/depth_image.hpp"
#include "motl/core/laser_scan.hpp"
#include "motl/core/lidar_point.hpp"
#include "motl/core/odometry.hpp"
#include "motl/core/time.hpp"
#include "motl/drivers/ros_messages.hpp"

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
// openni2_launch with camera_namespace /camera (the paper's launch files): the raw depth image.
inline constexpr const char* kDefaultDepthTopic = "/camera/depth/image_raw";
inline constexpr const char* kDefaultCameraInfoTopic = "/camera/depth/camera_info";
inline constexpr const char* kDefaultPointsTopic = "/velodyne_points";  // velodyne_pointcloud's
inline constexpr const char* kDefaultTfTopic = "/tf";
inline constexpr const char* kDefaultTfStaticTopic = "/tf_static";
inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kImageMd5 = "060021388200f6f0f447d0fcd9c64743";
inline constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";
inline constexpr const char* kCameraInfoMd5 = "c9a58c1b0b154e0e6da7578cb991d214";
inline constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";
inline constexpr const char* kPointCloud2Md5 = "1158d486dd51d683ce2f1be655c3c181";
inline constexpr const char* kPoseArrayType = "geometry_msgs/PoseArray";
inline constexpr const char* kPoseArrayMd5 = "916c28c5764443f268b296bb671b9d97";
inline constexpr const char* kMarkerArrayType = "visualization_msgs/MarkerArray";
inline constexpr const char* kMarkerArrayMd5 = "d155b9ce5188fbaf89745847fd5882d7";
// bayes_people_tracker's topics (the paper's tracker), for MOTL's tracks written as ROS messages.
inline constexpr const char* kDefaultTrackPosesTopic = "/people_tracker/pose_array";
inline constexpr const char* kDefaultTrackMarkersTopic = "/people_tracker/marker_array";
inline constexpr const char* kTfType = "tf2_msgs/TFMessage";
inline constexpr const char* kTfMd5 = "94810edda583a504dfda3829e70d7eec";
// The ROS velodyne driver publishes one VelodyneScan a revolution: ceil(754 packets/s / 10 Hz).
inline constexpr std::size_t kPacketsPerScan = 76;

// A track to draw (motl run --tracks-bag): where it is and where it goes, its colour and label.
struct TrackMarker {
  std::uint64_t id = 0;
  double x_m = 0.0, y_m = 0.0;
  double vx_mps = 0.0, vy_mps = 0.0;
  float r = 1.0f, g = 1.0f, b = 1.0f;
  std::string text;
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
  // Every depth Image on `image_topic` (encoding 16UC1 in millimetres or 32FC1 in metres, either
  // byte order; a 32FC1 value that is not finite, not positive or beyond 65.535 m is no data),
  // with the intrinsics (K) of the latest CameraInfo on `info_topic` stamped at or before it (the
  // first one for images before it). Throws BagError for another encoding, a CameraInfo of
  // another size or with unusable K, or no CameraInfo at all.
  std::uint64_t read_depth_images(const std::string& image_topic, const std::string& info_topic,
                                  const std::function<void(const DepthImage&)>& sink) const;
  // Every PointCloud2 on `topic` as one revolution (velodyne_pointcloud publishes one a turn), for
  // bags that hold points and no packets. Fields: x, y, z (FLOAT32 or FLOAT64) are needed;
  // intensity (any numeric type, clamped to 0..255), ring (0..15; without it, the ring of the
  // point's elevation on the VLP-16's 2-degree fan) and time (seconds after the header stamp, as
  // velodyne_pointcloud writes it; without it every point has the header stamp) are used when
  // present. Points that are not finite, at the origin (no return) or farther than 1 km are
  // skipped. Throws BagError for a cloud without x, y or z, or whose sizes do not fit its data.
  std::uint64_t read_point_clouds(const std::string& topic, const std::function<void(const Revolution&)>& sink) const;
  // The header frame_id of the first message on `topic` (a message type that starts with a
  // std_msgs/Header); empty when the topic has no message.
  std::string first_frame_id(const std::string& topic) const;
  // Every transform of every TFMessage on `topic` (tf or tf_static), in bag time order.
  std::uint64_t read_transforms(const std::string& topic, const std::function<void(const Transform&)>& sink) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class Compression { kNone, kBz2, kLz4 };  // of the bag's chunks, as rosbag writes them

class BagWriter {
 public:
  explicit BagWriter(const std::string& path, Compression compression = Compression::kNone);  // throws BagError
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
  // A 16UC1 sensor_msgs/Image (millimetres, little-endian) and its sensor_msgs/CameraInfo (K and
  // P from the intrinsics, no distortion), both stamped with the frame's stamp.
  void write_depth_image(const std::string& image_topic, const std::string& info_topic, const DepthImage& frame,
                         const std::string& frame_id);
  // A revolution as velodyne_pointcloud publishes it: fields x, y, z, intensity (FLOAT32), ring
  // (UINT16), time (FLOAT32 seconds after the header stamp, which is the revolution's start).
  void write_point_cloud(const std::string& topic, const Revolution& revolution, const std::string& frame_id);
  // Positions as a geometry_msgs/PoseArray (z = 0, heading `yaw_rad[i]` when given, else none).
  void write_pose_array(const std::string& topic, TimeNs stamp_ns, const std::string& frame_id,
                        const std::vector<std::pair<double, double>>& positions,
                        const std::vector<double>& yaw_rad = {});
  // Tracks as RViz draws them, a visualization_msgs/MarkerArray: a DELETEALL (the last frame's
  // markers go), then per track a cylinder (0.5 m wide, 1.7 m high, its colour, lifetime 0.5 s),
  // an arrow of its velocity and its text above it.
  void write_track_markers(const std::string& topic, TimeNs stamp_ns, const std::string& frame_id,
                           const std::vector<TrackMarker>& tracks);
  // One TFMessage with `transforms`, at bag time `stamp_ns`.
  void write_transforms(const std::string& topic, const std::vector<Transform>& transforms, TimeNs stamp_ns);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::rosbag_io
