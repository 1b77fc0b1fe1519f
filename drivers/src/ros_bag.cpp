// ROS1 bags through Debian's rosbag_storage (drivers/include/motl/drivers/ros_bag.hpp).
//
// velodyne_msgs is not packaged in Debian, so VelodyneScan travels as raw serialized bytes with
// its type, md5 sum and definition (the way rosbag's own MessageInstance is written back); nav_msgs
// is packaged and used as it is.
#include "motl/drivers/ros_bag.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

namespace motl::rosbag_io {
namespace {

// velodyne_msgs/VelodyneScan as the ROS velodyne driver defines it (its md5 sum is
// kVelodyneScanMd5; tests check it against genpy's).
constexpr const char* kVelodyneScanDefinition =
    "# Velodyne LIDAR scan packets.\n"
    "\n"
    "Header           header         # standard ROS message header\n"
    "VelodynePacket[] packets        # vector of raw packets\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "# Standard metadata for higher-level stamped data types.\n"
    "# This is generally used to communicate timestamped data \n"
    "# in a particular coordinate frame.\n"
    "# \n"
    "# sequence ID: consecutively increasing ID \n"
    "uint32 seq\n"
    "#Two-integer timestamp that is expressed as:\n"
    "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')\n"
    "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')\n"
    "# time-handling sugar is provided by the client library\n"
    "time stamp\n"
    "#Frame this data is associated with\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: velodyne_msgs/VelodynePacket\n"
    "# Raw Velodyne LIDAR packet.\n"
    "\n"
    "time stamp              # packet timestamp\n"
    "uint8[1206] data        # packet contents\n";

// sensor_msgs/LaserScan (md5 kLaserScanMd5), written raw like VelodyneScan: Debian's
// libsensor-msgs-dev would do, one fewer package does too.
constexpr const char* kLaserScanDefinition =
    "Header header\n"
    "float32 angle_min\n"
    "float32 angle_max\n"
    "float32 angle_increment\n"
    "float32 time_increment\n"
    "float32 scan_time\n"
    "float32 range_min\n"
    "float32 range_max\n"
    "float32[] ranges\n"
    "float32[] intensities\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "uint32 seq\n"
    "time stamp\n"
    "string frame_id\n";

#define MOTL_ROS_HEADER_DEFINITION                                                   \
  "================================================================================\n" \
  "MSG: std_msgs/Header\n"                                                            \
  "uint32 seq\n"                                                                      \
  "time stamp\n"                                                                      \
  "string frame_id\n"

// sensor_msgs/Image (md5 kImageMd5), CameraInfo (kCameraInfoMd5) and tf2_msgs/TFMessage
// (kTfMd5), raw like LaserScan; tests check every definition's md5 sum with genpy.
constexpr const char* kImageDefinition =
    "Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "string encoding\n"
    "uint8 is_bigendian\n"
    "uint32 step\n"
    "uint8[] data\n"
    "\n" MOTL_ROS_HEADER_DEFINITION;

constexpr const char* kCameraInfoDefinition =
    "Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "string distortion_model\n"
    "float64[] D\n"
    "float64[9] K\n"
    "float64[9] R\n"
    "float64[12] P\n"
    "uint32 binning_x\n"
    "uint32 binning_y\n"
    "RegionOfInterest roi\n"
    "\n" MOTL_ROS_HEADER_DEFINITION
    "\n"
    "================================================================================\n"
    "MSG: sensor_msgs/RegionOfInterest\n"
    "uint32 x_offset\n"
    "uint32 y_offset\n"
    "uint32 height\n"
    "uint32 width\n"
    "bool do_rectify\n";

constexpr const char* kPointCloud2Definition =
    "Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "PointField[] fields\n"
    "bool is_bigendian\n"
    "uint32 point_step\n"
    "uint32 row_step\n"
    "uint8[] data\n"
    "bool is_dense\n"
    "\n" MOTL_ROS_HEADER_DEFINITION
    "\n"
    "================================================================================\n"
    "MSG: sensor_msgs/PointField\n"
    "uint8 INT8    = 1\n"
    "uint8 UINT8   = 2\n"
    "uint8 INT16   = 3\n"
    "uint8 UINT16  = 4\n"
    "uint8 INT32   = 5\n"
    "uint8 UINT32  = 6\n"
    "uint8 FLOAT32 = 7\n"
    "uint8 FLOAT64 = 8\n"
    "\n"
    "string name\n"
    "uint32 offset\n"
    "uint8  datatype\n"
    "uint32 count\n";

#define MOTL_ROS_POSE_DEFINITION                                                     \
  "================================================================================\n" \
  "MSG: geometry_msgs/Pose\n"                                                         \
  "Point position\n"                                                                  \
  "Quaternion orientation\n"                                                          \
  "\n"                                                                                \
  "================================================================================\n" \
  "MSG: geometry_msgs/Point\n"                                                        \
  "float64 x\n"                                                                       \
  "float64 y\n"                                                                       \
  "float64 z\n"                                                                       \
  "\n"                                                                                \
  "================================================================================\n" \
  "MSG: geometry_msgs/Quaternion\n"                                                   \
  "float64 x\n"                                                                       \
  "float64 y\n"                                                                       \
  "float64 z\n"                                                                       \
  "float64 w\n"

constexpr const char* kPoseArrayDefinition =
    "Header header\n"
    "geometry_msgs/Pose[] poses\n"
    "\n" MOTL_ROS_HEADER_DEFINITION "\n" MOTL_ROS_POSE_DEFINITION;

constexpr const char* kMarkerArrayDefinition =
    "visualization_msgs/Marker[] markers\n"
    "\n"
    "================================================================================\n"
    "MSG: visualization_msgs/Marker\n"
    "uint8 ARROW=0\n"
    "uint8 CUBE=1\n"
    "uint8 SPHERE=2\n"
    "uint8 CYLINDER=3\n"
    "uint8 LINE_STRIP=4\n"
    "uint8 LINE_LIST=5\n"
    "uint8 CUBE_LIST=6\n"
    "uint8 SPHERE_LIST=7\n"
    "uint8 POINTS=8\n"
    "uint8 TEXT_VIEW_FACING=9\n"
    "uint8 MESH_RESOURCE=10\n"
    "uint8 TRIANGLE_LIST=11\n"
    "uint8 ADD=0\n"
    "uint8 MODIFY=0\n"
    "uint8 DELETE=2\n"
    "uint8 DELETEALL=3\n"
    "Header header\n"
    "string ns\n"
    "int32 id\n"
    "int32 type\n"
    "int32 action\n"
    "geometry_msgs/Pose pose\n"
    "geometry_msgs/Vector3 scale\n"
    "std_msgs/ColorRGBA color\n"
    "duration lifetime\n"
    "bool frame_locked\n"
    "geometry_msgs/Point[] points\n"
    "std_msgs/ColorRGBA[] colors\n"
    "string text\n"
    "string mesh_resource\n"
    "bool mesh_use_embedded_materials\n"
    "\n" MOTL_ROS_HEADER_DEFINITION "\n" MOTL_ROS_POSE_DEFINITION
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/ColorRGBA\n"
    "float32 r\n"
    "float32 g\n"
    "float32 b\n"
    "float32 a\n";

#undef MOTL_ROS_POSE_DEFINITION

constexpr const char* kTfDefinition =
    "geometry_msgs/TransformStamped[] transforms\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/TransformStamped\n"
    "Header header\n"
    "string child_frame_id\n"
    "Transform transform\n"
    "\n" MOTL_ROS_HEADER_DEFINITION
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Transform\n"
    "Vector3 translation\n"
    "Quaternion rotation\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "float64 w\n";

#undef MOTL_ROS_HEADER_DEFINITION

// A serialized message of a type this build has no C++ class for.
struct RawMessage {
  std::vector<std::uint8_t> bytes;
  const char* type = kVelodyneScanType;
  const char* md5 = kVelodyneScanMd5;
  const char* definition = kVelodyneScanDefinition;
};

TimeNs to_ns(const ros::Time& t) { return static_cast<TimeNs>(t.sec) * kNsPerS + static_cast<TimeNs>(t.nsec); }

ros::Time to_ros(TimeNs ns) {
  if (ns < 0) throw BagError("cannot store a time before 1970 in a bag (" + std::to_string(ns) + " ns)");
  ros::Time t;
  t.sec = static_cast<std::uint32_t>(ns / kNsPerS);
  t.nsec = static_cast<std::uint32_t>(ns % kNsPerS);
  return t;
}

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_f32(std::vector<std::uint8_t>& out, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_u32(out, bits);
}
void put_f64(std::vector<std::uint8_t>& out, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_u32(out, static_cast<std::uint32_t>(bits));
  put_u32(out, static_cast<std::uint32_t>(bits >> 32));
}
void put_string(std::vector<std::uint8_t>& out, const std::string& s) {
  put_u32(out, static_cast<std::uint32_t>(s.size()));
  out.insert(out.end(), s.begin(), s.end());
}
void put_time(std::vector<std::uint8_t>& out, TimeNs ns) {
  const ros::Time t = to_ros(ns);
  put_u32(out, t.sec);
  put_u32(out, t.nsec);
}
void put_header(std::vector<std::uint8_t>& out, std::uint32_t seq, TimeNs stamp_ns, const std::string& frame_id) {
  put_u32(out, seq);
  put_time(out, stamp_ns);
  put_string(out, frame_id);
}

}  // namespace
}  // namespace motl::rosbag_io

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<motl::rosbag_io::RawMessage> {
  static const char* value(const motl::rosbag_io::RawMessage& m) { return m.md5; }
};
template <>
struct DataType<motl::rosbag_io::RawMessage> {
  static const char* value(const motl::rosbag_io::RawMessage& m) { return m.type; }
};
template <>
struct Definition<motl::rosbag_io::RawMessage> {
  static const char* value(const motl::rosbag_io::RawMessage& m) { return m.definition; }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<motl::rosbag_io::RawMessage> {
  template <typename Stream>
  inline static void write(Stream& stream, const motl::rosbag_io::RawMessage& m) {
    std::memcpy(stream.advance(static_cast<std::uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  inline static std::uint32_t serializedLength(const motl::rosbag_io::RawMessage& m) {
    return static_cast<std::uint32_t>(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace motl::rosbag_io {

struct BagReader::Impl {
  std::string path;
  rosbag::Bag bag;
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    // rosbag's own words say what is wrong (not a bag, unindexed, truncated).
    throw BagError(path + ": cannot read as a ROS1 bag: " + e.what());
  }
}

BagReader::~BagReader() = default;

std::vector<TopicInfo> BagReader::topics() const {
  std::vector<TopicInfo> out;
  try {
    rosbag::View view(impl_->bag);
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      TopicInfo info{c->topic, c->datatype, c->md5sum, 0};
      out.push_back(info);
    }
    for (TopicInfo& t : out) {
      rosbag::View one(impl_->bag, rosbag::TopicQuery(t.topic));
      t.messages = one.size();
    }
  } catch (const std::exception& e) {
    throw BagError(impl_->path + ": " + e.what());
  }
  return out;
}

bool BagReader::has_topic(const std::string& topic) const {
  try {
    return !rosbag::View(impl_->bag, rosbag::TopicQuery(topic)).getConnections().empty();
  } catch (const std::exception& e) {
    throw BagError(impl_->path + ": " + e.what());
  }
}

namespace {

// The connections of `topic`, all of type `type` (and md5 `md5` when given), or a BagError.
void check_topic(const std::string& path, rosbag::Bag& bag, const std::string& topic, const std::string& type,
                 const char* md5) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  const auto connections = view.getConnections();
  if (connections.empty()) {
    std::string present;
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      present += (present.empty() ? "" : ", ") + c->topic + " (" + c->datatype + ")";
    throw BagError(path + ": no topic " + topic + " (the bag has " + (present.empty() ? "no topics" : present) + ")");
  }
  for (const rosbag::ConnectionInfo* c : connections) {
    if (c->datatype != type)
      throw BagError(path + ": topic " + topic + " is " + c->datatype + ", expected " + type);
    if (md5 != nullptr && c->md5sum != md5)
      throw BagError(path + ": topic " + topic + " is " + type + " with md5 sum " + c->md5sum + ", expected " + md5 +
                     " (another version of the message)");
  }
}

// The message's serialized bytes, as they are in the bag.
void serialized(const rosbag::MessageInstance& m, std::vector<std::uint8_t>& buffer) {
  buffer.resize(m.size());
  ros::serialization::OStream out(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  m.write(out);
}

// Every message of `topic` (checked first to be of `type`, and `md5` when given) in bag time
// order, handed to `each`. A BagError from `each` is given the bag, the topic, the message's
// index and bag time; anything else thrown (rosbag's own errors, a sink's I/O) the bag, the topic
// and how far it got. Returns the number of messages.
template <typename Each>
std::uint64_t for_each_message(const std::string& path, rosbag::Bag& bag, const std::string& topic,
                               const std::string& type, const char* md5, Each&& each) {
  std::uint64_t n = 0;
  try {
    check_topic(path, bag, topic, type, md5);
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view) {
      try {
        each(m);
      } catch (const BagError& e) {
        throw BagError(path + ": topic " + topic + ", message " + std::to_string(n) + " (bag time " +
                       std::to_string(to_ns(m.getTime())) + " ns): " + e.what());
      }
      ++n;
    }
  } catch (const BagError&) {
    throw;
  } catch (const std::exception& e) {
    throw BagError(path + ": topic " + topic + ", after " + std::to_string(n) + " messages: " + e.what());
  }
  return n;
}

}  // namespace

void BagReader::check_topic(const std::string& topic, const std::string& type, const char* md5) const {
  try {
    rosbag_io::check_topic(impl_->path, impl_->bag, topic, type, md5);
  } catch (const BagError&) {
    throw;
  } catch (const std::exception& e) {
    throw BagError(impl_->path + ": topic " + topic + ": " + e.what());
  }
}

std::uint64_t BagReader::read_vlp16(const std::string& topic, const std::function<void(const Vlp16Packet&)>& sink) const {
  std::vector<std::uint8_t> buffer;
  return for_each_message(impl_->path, impl_->bag, topic, kVelodyneScanType, kVelodyneScanMd5,
                          [&](const rosbag::MessageInstance& m) {
                            serialized(m, buffer);
                            decode_velodyne_scan(buffer, sink);
                          });
}

std::uint64_t BagReader::read_odometry(const std::string& topic, const std::function<void(const Odometry&)>& sink) const {
  return for_each_message(impl_->path, impl_->bag, topic, kOdometryType, kOdometryMd5,
                          [&](const rosbag::MessageInstance& m) {
                            const nav_msgs::Odometry::ConstPtr msg = m.instantiate<nav_msgs::Odometry>();
                            if (!msg) throw BagError(std::string("not a ") + kOdometryType);
                            Odometry o;
                            o.stamp_ns = to_ns(msg->header.stamp);
                            o.x_m = msg->pose.pose.position.x;
                            o.y_m = msg->pose.pose.position.y;
                            const auto& q = msg->pose.pose.orientation;
                            o.yaw_rad = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
                            o.has_velocity = true;  // nav_msgs/Odometry's twist is in the child (base) frame
                            o.forward_mps = msg->twist.twist.linear.x;
                            o.left_mps = msg->twist.twist.linear.y;
                            o.yaw_rate_radps = msg->twist.twist.angular.z;
                            sink(o);
                          });
}

std::uint64_t BagReader::read_laser_scans(const std::string& topic,
                                          const std::function<void(const LaserScan&)>& sink) const {
  std::vector<std::uint8_t> buffer;
  LaserScan scan;
  return for_each_message(impl_->path, impl_->bag, topic, kLaserScanType, kLaserScanMd5, [&](const rosbag::MessageInstance& m) {
    serialized(m, buffer);
    decode_laser_scan(buffer, scan);
    sink(scan);
  });
}

std::uint64_t BagReader::read_depth_images(const std::string& image_topic, const std::string& info_topic,
                                           const std::function<void(const DepthImage&)>& sink) const {
  // The camera's intrinsics first: CameraInfo is small and changes rarely (never, for a camera
  // that is not re-calibrated while it records).
  std::vector<CameraInfo> infos;
  std::vector<std::uint8_t> buffer;
  for_each_message(impl_->path, impl_->bag, info_topic, kCameraInfoType, kCameraInfoMd5,
                   [&](const rosbag::MessageInstance& m) {
                     serialized(m, buffer);
                     infos.push_back(decode_camera_info(buffer));
                   });
  if (infos.empty()) throw BagError(impl_->path + ": topic " + info_topic + " has no CameraInfo message");
  std::size_t info_at = 0;
  DepthImage frame;
  return for_each_message(
      impl_->path, impl_->bag, image_topic, kImageType, kImageMd5, [&](const rosbag::MessageInstance& m) {
        serialized(m, buffer);
        decode_depth_image(buffer, frame);
        while (info_at + 1 < infos.size() && infos[info_at + 1].stamp_ns <= frame.stamp_ns) ++info_at;
        const CameraInfo& info = infos[info_at];
        if (info.width != static_cast<std::uint32_t>(frame.width) || info.height != static_cast<std::uint32_t>(frame.height))
          throw BagError("a " + std::to_string(frame.width) + "x" + std::to_string(frame.height) + " image with a " +
                         std::to_string(info.width) + "x" + std::to_string(info.height) + " CameraInfo on " + info_topic);
        frame.intrinsics = info.k;
        sink(frame);
      });
}

std::uint64_t BagReader::read_point_clouds(const std::string& topic,
                                           const std::function<void(const Revolution&)>& sink) const {
  std::vector<std::uint8_t> buffer;
  Revolution rev;
  std::uint64_t index = 0;
  return for_each_message(impl_->path, impl_->bag, topic, kPointCloud2Type, kPointCloud2Md5,
                          [&](const rosbag::MessageInstance& m) {
                            serialized(m, buffer);
                            decode_point_cloud(buffer, rev);
                            rev.index = index++;
                            sink(rev);
                          });
}

std::string BagReader::first_frame_id(const std::string& topic) const {
  try {
    rosbag::View view(impl_->bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view) {
      std::vector<std::uint8_t> buffer;
      serialized(m, buffer);
      return decode_frame_id(buffer);
    }
  } catch (const std::exception& e) {
    throw BagError(impl_->path + ": topic " + topic + ", first message: " + e.what());
  }
  return {};
}

std::uint64_t BagReader::read_transforms(const std::string& topic, const std::function<void(const Transform&)>& sink) const {
  std::vector<std::uint8_t> buffer;
  return for_each_message(impl_->path, impl_->bag, topic, kTfType, kTfMd5, [&](const rosbag::MessageInstance& m) {
    serialized(m, buffer);
    decode_transforms(buffer, sink);
  });
}

struct BagWriter::Impl {
  std::string path;
  rosbag::Bag bag;
  std::uint32_t scan_seq = 0, odometry_seq = 0, depth_seq = 0, tf_seq = 0, pose_seq = 0, marker_seq = 0;

  void write(const std::string& topic, TimeNs stamp_ns, const RawMessage& m) {
    try {
      bag.write(topic, to_ros(stamp_ns), m);
    } catch (const BagError&) {
      throw;
    } catch (const std::exception& e) {
      throw BagError(path + ": writing " + topic + ": " + e.what());
    }
  }
};

BagWriter::BagWriter(const std::string& path, Compression compression) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    impl_->bag.setCompression(compression == Compression::kLz4   ? rosbag::compression::LZ4
                              : compression == Compression::kBz2 ? rosbag::compression::BZ2
                                                                 : rosbag::compression::Uncompressed);
  } catch (const std::exception& e) {
    throw BagError(path + ": cannot create a bag: " + e.what());
  }
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {
  }
}

void BagWriter::write_vlp16_scan(const std::string& topic, const std::vector<Vlp16Packet>& packets,
                                 const std::string& frame_id) {
  if (packets.empty()) return;
  RawMessage m;
  m.bytes.reserve(24 + frame_id.size() + packets.size() * (8 + kVlp16PacketBytes));
  put_header(m.bytes, impl_->scan_seq++, packets.back().stamp_ns, frame_id);
  put_u32(m.bytes, static_cast<std::uint32_t>(packets.size()));
  for (const Vlp16Packet& p : packets) {
    put_time(m.bytes, p.stamp_ns);
    m.bytes.insert(m.bytes.end(), p.bytes.begin(), p.bytes.end());
  }
  impl_->write(topic, packets.back().stamp_ns, m);
}

void BagWriter::write_odometry(const std::string& topic, const Odometry& o, const std::string& frame_id,
                               const std::string& child_frame_id) {
  nav_msgs::Odometry msg;
  msg.header.seq = impl_->odometry_seq++;
  msg.header.stamp = to_ros(o.stamp_ns);
  msg.header.frame_id = frame_id;
  msg.child_frame_id = child_frame_id;
  msg.pose.pose.position.x = o.x_m;
  msg.pose.pose.position.y = o.y_m;
  msg.pose.pose.orientation.z = std::sin(o.yaw_rad / 2.0);
  msg.pose.pose.orientation.w = std::cos(o.yaw_rad / 2.0);
  msg.twist.twist.linear.x = o.forward_mps;
  msg.twist.twist.linear.y = o.left_mps;
  msg.twist.twist.angular.z = o.yaw_rate_radps;
  try {
    impl_->bag.write(topic, msg.header.stamp, msg);
  } catch (const std::exception& e) {
    throw BagError(impl_->path + ": writing " + topic + ": " + e.what());
  }
}

void BagWriter::write_laser_scan(const std::string& topic, const LaserScan& scan, const std::string& frame_id) {
  RawMessage m;
  m.type = kLaserScanType;
  m.md5 = kLaserScanMd5;
  m.definition = kLaserScanDefinition;
  const std::size_t n = scan.range_m.size();
  put_header(m.bytes, static_cast<std::uint32_t>(scan.sequence), scan.first_step_ns, frame_id);
  put_f32(m.bytes, static_cast<float>(scan.first_angle_rad));
  put_f32(m.bytes, static_cast<float>(scan.angle_rad(n == 0 ? 0 : n - 1)));
  put_f32(m.bytes, static_cast<float>(scan.angle_increment_rad));
  put_f32(m.bytes, static_cast<float>(static_cast<double>(scan.step_period_ns) * 1e-9));
  put_f32(m.bytes, static_cast<float>(static_cast<double>(scan.step_period_ns) * 1e-9 * static_cast<double>(n)));
  put_f32(m.bytes, scan.min_range_m);
  put_f32(m.bytes, scan.max_range_m);
  put_u32(m.bytes, static_cast<std::uint32_t>(n));
  for (const float r : scan.range_m) put_f32(m.bytes, r);
  put_u32(m.bytes, static_cast<std::uint32_t>(scan.intensity.size()));
  for (const float v : scan.intensity) put_f32(m.bytes, v);
  impl_->write(topic, scan.first_step_ns, m);
}

void BagWriter::write_depth_image(const std::string& image_topic, const std::string& info_topic, const DepthImage& f,
                                  const std::string& frame_id) {
  const std::uint32_t seq = impl_->depth_seq++;
  RawMessage info;
  info.type = kCameraInfoType;
  info.md5 = kCameraInfoMd5;
  info.definition = kCameraInfoDefinition;
  put_header(info.bytes, seq, f.stamp_ns, frame_id);
  put_u32(info.bytes, static_cast<std::uint32_t>(f.height));
  put_u32(info.bytes, static_cast<std::uint32_t>(f.width));
  put_string(info.bytes, "plumb_bob");
  put_u32(info.bytes, 5);  // D: no distortion
  for (int i = 0; i < 5; ++i) put_f64(info.bytes, 0.0);
  const CameraIntrinsics& k = f.intrinsics;
  for (const double v : {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0}) put_f64(info.bytes, v);
  for (const double v : {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}) put_f64(info.bytes, v);
  for (const double v : {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0}) put_f64(info.bytes, v);
  for (int i = 0; i < 6; ++i) put_u32(info.bytes, 0);  // binning, roi offsets and size
  info.bytes.push_back(0);                             // roi.do_rectify
  impl_->write(info_topic, f.stamp_ns, info);

  RawMessage image;
  image.type = kImageType;
  image.md5 = kImageMd5;
  image.definition = kImageDefinition;
  put_header(image.bytes, seq, f.stamp_ns, frame_id);
  put_u32(image.bytes, static_cast<std::uint32_t>(f.height));
  put_u32(image.bytes, static_cast<std::uint32_t>(f.width));
  put_string(image.bytes, "16UC1");
  image.bytes.push_back(0);  // little-endian
  put_u32(image.bytes, static_cast<std::uint32_t>(f.width) * 2);
  put_u32(image.bytes, static_cast<std::uint32_t>(f.depth_mm.size() * 2));
  for (const std::uint16_t v : f.depth_mm) {
    image.bytes.push_back(static_cast<std::uint8_t>(v));
    image.bytes.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  impl_->write(image_topic, f.stamp_ns, image);
}

void BagWriter::write_point_cloud(const std::string& topic, const Revolution& r, const std::string& frame_id) {
  RawMessage m;
  m.type = kPointCloud2Type;
  m.md5 = kPointCloud2Md5;
  m.definition = kPointCloud2Definition;
  put_header(m.bytes, static_cast<std::uint32_t>(r.index), r.start_ns, frame_id);
  put_u32(m.bytes, 1);
  put_u32(m.bytes, static_cast<std::uint32_t>(r.points.size()));
  const std::pair<const char*, std::pair<std::uint32_t, std::uint8_t>> fields[] = {
      {"x", {0, 7}}, {"y", {4, 7}}, {"z", {8, 7}}, {"intensity", {12, 7}}, {"ring", {16, 4}}, {"time", {18, 7}}};
  put_u32(m.bytes, 6);
  for (const auto& [name, where] : fields) {
    put_string(m.bytes, name);
    put_u32(m.bytes, where.first);
    m.bytes.push_back(where.second);
    put_u32(m.bytes, 1);
  }
  constexpr std::uint32_t kStep = 22;
  m.bytes.push_back(0);  // little-endian
  put_u32(m.bytes, kStep);
  put_u32(m.bytes, kStep * static_cast<std::uint32_t>(r.points.size()));
  put_u32(m.bytes, kStep * static_cast<std::uint32_t>(r.points.size()));
  for (const LidarPoint& p : r.points) {
    put_f32(m.bytes, p.x_m);
    put_f32(m.bytes, p.y_m);
    put_f32(m.bytes, p.z_m);
    put_f32(m.bytes, static_cast<float>(p.intensity));
    m.bytes.push_back(p.ring);
    m.bytes.push_back(0);
    put_f32(m.bytes, static_cast<float>(static_cast<double>(p.stamp_ns - r.start_ns) * 1e-9));
  }
  m.bytes.push_back(1);  // is_dense
  impl_->write(topic, r.start_ns, m);
}

namespace {

void put_pose(std::vector<std::uint8_t>& out, double x, double y, double z, double yaw) {
  for (const double v : {x, y, z, 0.0, 0.0, std::sin(yaw / 2.0), std::cos(yaw / 2.0)}) put_f64(out, v);
}

}  // namespace

void BagWriter::write_pose_array(const std::string& topic, TimeNs stamp_ns, const std::string& frame_id,
                                 const std::vector<std::pair<double, double>>& positions,
                                 const std::vector<double>& yaw_rad) {
  RawMessage m;
  m.type = kPoseArrayType;
  m.md5 = kPoseArrayMd5;
  m.definition = kPoseArrayDefinition;
  put_header(m.bytes, impl_->pose_seq++, stamp_ns, frame_id);
  put_u32(m.bytes, static_cast<std::uint32_t>(positions.size()));
  for (std::size_t i = 0; i < positions.size(); ++i)
    put_pose(m.bytes, positions[i].first, positions[i].second, 0.0, i < yaw_rad.size() ? yaw_rad[i] : 0.0);
  impl_->write(topic, stamp_ns, m);
}

void BagWriter::write_track_markers(const std::string& topic, TimeNs stamp_ns, const std::string& frame_id,
                                    const std::vector<TrackMarker>& tracks) {
  RawMessage m;
  m.type = kMarkerArrayType;
  m.md5 = kMarkerArrayMd5;
  m.definition = kMarkerArrayDefinition;
  const std::uint32_t seq = impl_->marker_seq++;
  enum : std::int32_t { kArrow = 0, kCylinder = 3, kText = 9, kAdd = 0, kDeleteAll = 3 };
  const auto marker = [&](const char* ns, std::int32_t id, std::int32_t type, std::int32_t action, double x, double y,
                          double z, double yaw, double sx, double sy, double sz, const TrackMarker* t, float alpha,
                          const std::string& text) {
    put_header(m.bytes, seq, stamp_ns, frame_id);
    put_string(m.bytes, ns);
    for (const std::int32_t v : {id, type, action}) put_u32(m.bytes, static_cast<std::uint32_t>(v));
    put_pose(m.bytes, x, y, z, yaw);
    for (const double v : {sx, sy, sz}) put_f64(m.bytes, v);
    for (const float v : {t ? t->r : 0.0f, t ? t->g : 0.0f, t ? t->b : 0.0f, alpha}) put_f32(m.bytes, v);
    put_u32(m.bytes, 0);              // lifetime: 0.5 s
    put_u32(m.bytes, 500'000'000u);
    m.bytes.push_back(0);             // frame_locked
    put_u32(m.bytes, 0);              // points
    put_u32(m.bytes, 0);              // colors
    put_string(m.bytes, text);
    put_string(m.bytes, "");          // mesh_resource
    m.bytes.push_back(0);             // mesh_use_embedded_materials
  };
  put_u32(m.bytes, static_cast<std::uint32_t>(1 + 3 * tracks.size()));
  marker("", 0, kCylinder, kDeleteAll, 0, 0, 0, 0, 0, 0, 0, nullptr, 0.0f, "");
  for (const TrackMarker& t : tracks) {
    const auto id = static_cast<std::int32_t>(t.id & 0x7FFFFFFF);
    const double speed = std::hypot(t.vx_mps, t.vy_mps);
    marker("tracks", id, kCylinder, kAdd, t.x_m, t.y_m, 0.85, 0.0, 0.5, 0.5, 1.7, &t, 0.6f, "");
    marker("velocities", id, kArrow, kAdd, t.x_m, t.y_m, 1.0, std::atan2(t.vy_mps, t.vx_mps), std::max(speed, 0.01), 0.08,
           0.08, &t, 1.0f, "");
    marker("labels", id, kText, kAdd, t.x_m, t.y_m, 2.0, 0.0, 0.0, 0.0, 0.3, &t, 1.0f, t.text);
  }
  impl_->write(topic, stamp_ns, m);
}

void BagWriter::write_transforms(const std::string& topic, const std::vector<Transform>& transforms, TimeNs stamp_ns) {
  RawMessage m;
  m.type = kTfType;
  m.md5 = kTfMd5;
  m.definition = kTfDefinition;
  put_u32(m.bytes, static_cast<std::uint32_t>(transforms.size()));
  for (const Transform& t : transforms) {
    put_header(m.bytes, impl_->tf_seq++, t.stamp_ns, t.parent);
    put_string(m.bytes, t.child);
    for (const double v : {t.x, t.y, t.z, t.qx, t.qy, t.qz, t.qw}) put_f64(m.bytes, v);
  }
  impl_->write(topic, stamp_ns, m);
}

void BagWriter::close() {
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw BagError(impl_->path + ": closing: " + e.what());
  }
}

}  // namespace motl::rosbag_io
