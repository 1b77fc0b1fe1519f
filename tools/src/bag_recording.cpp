#include "bag_recording.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

#include "motl/core/depth_frame_codec.hpp"
#include "motl/core/depth_image.hpp"
#include "motl/core/laser_scan_codec.hpp"
#include "motl/core/revolution_codec.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_wire.hpp"
#include "motl/sim/odometry_csv.hpp"
#include "motl/sim/recording.hpp"
#include "labelled_revolutions.hpp"
#include "offline_run.hpp"
#include "recorded_depth.hpp"
#include "recorded_scans.hpp"
#include "scene_mount.hpp"

namespace motl::tools {

namespace fs = std::filesystem;

namespace {

// Camera optical axes in its body frame (x forward, y left, z up): x right, y down, z forward.
const Eigen::Matrix3d kBodyOptical = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();

rosbag_io::Transform transform_of(const Eigen::Isometry3d& t, const std::string& child, TimeNs stamp_ns) {
  rosbag_io::Transform out;
  out.stamp_ns = stamp_ns;
  out.parent = "base_link";
  out.child = child;
  out.x = t.translation().x();
  out.y = t.translation().y();
  out.z = t.translation().z();
  const Eigen::Quaterniond q(t.rotation());
  out.qx = q.x();
  out.qy = q.y();
  out.qz = q.z();
  out.qw = q.w();
  return out;
}

// A record file (header, then what `read` emits) at `path` when `wanted`; otherwise none there (an
// earlier import's file is not this bag's). Returns `read`'s count.
std::uint64_t write_records(
    const fs::path& path, bool wanted, const std::vector<std::uint8_t>& header,
    const std::function<std::uint64_t(const std::function<void(std::vector<std::uint8_t>&)>&)>& read) {
  if (!wanted) {
    std::error_code ec;
    fs::remove(path, ec);
    return 0;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot create");
  const auto emit = [&](std::vector<std::uint8_t>& bytes) {
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  };
  std::vector<std::uint8_t> first = header;
  emit(first);
  const std::uint64_t n = read(emit);
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": write failed");
  return n;
}

BagImport import_files(const std::string& bag, const std::string& dir, const BagTopics& topics, bool quiet,
                       bool& writing) {
  rosbag_io::BagReader reader(bag);
  BagImport r;
  // Every topic is checked (present, of its type and md5 sum) before anything is written. The
  // VLP-16 as packets, or as points when the bag has only those (or the user asks for them).
  r.from_points = topics.points_required || (!topics.vlp16_required && !reader.has_topic(topics.vlp16) &&
                                             reader.has_topic(topics.points));
  if (r.from_points) {
    reader.check_topic(topics.points, rosbag_io::kPointCloud2Type, rosbag_io::kPointCloud2Md5);
  } else {
    reader.check_topic(topics.vlp16, rosbag_io::kVelodyneScanType, rosbag_io::kVelodyneScanMd5);
  }
  r.with_odometry = topics.odometry_required || reader.has_topic(topics.odometry);
  if (r.with_odometry) reader.check_topic(topics.odometry, rosbag_io::kOdometryType, rosbag_io::kOdometryMd5);
  r.with_laser_scans = topics.laser_scan_required || reader.has_topic(topics.laser_scan);
  if (r.with_laser_scans) reader.check_topic(topics.laser_scan, rosbag_io::kLaserScanType, rosbag_io::kLaserScanMd5);
  r.with_depth = topics.depth_required || reader.has_topic(topics.depth);
  if (r.with_depth) {
    reader.check_topic(topics.depth, rosbag_io::kImageType, rosbag_io::kImageMd5);
    reader.check_topic(topics.camera_info, rosbag_io::kCameraInfoType, rosbag_io::kCameraInfoMd5);
  }
  fs::create_directories(dir);
  writing = true;
  const fs::path pcap_path = fs::path(dir) / "vlp16.pcap";
  if (!r.from_points) {
    PcapWriter pcap(pcap_path.string());
    TimeNs last_ns = 0;
    r.scans = reader.read_vlp16(topics.vlp16, [&](const rosbag_io::Vlp16Packet& p) {
      r.out_of_order_packets += p.stamp_ns < last_ns;
      last_ns = std::max(last_ns, p.stamp_ns);
      pcap.write(p.stamp_ns, sim::kSensorIp, vlp16::kDefaultDataPort, sim::kHostIp, vlp16::kDefaultDataPort,
                 p.bytes.data(), p.bytes.size());
      if (++r.packets % 20000 == 0 && !quiet)
        std::fprintf(stderr, "\r%s: %llu VLP-16 packets", bag.c_str(), static_cast<unsigned long long>(r.packets));
    });
    pcap.close();
  } else {
    std::error_code ec;
    fs::remove(pcap_path, ec);  // revolutions.bin is read only where there is no vlp16.pcap
  }
  r.scans += write_records(fs::path(dir) / "revolutions.bin", r.from_points, encode_revolution_file_header(),
                           [&](const std::function<void(std::vector<std::uint8_t>&)>& emit) {
                             std::vector<std::uint8_t> bytes;
                             return reader.read_point_clouds(topics.points, [&](const Revolution& rev) {
                               bytes.clear();
                               append_revolution_record(rev, bytes);
                               emit(bytes);
                               r.packets += rev.points.size();
                             });
                           });
  const fs::path csv_path = fs::path(dir) / "odom.csv";
  // Without an Odometry topic, the base's odom -> base_link transforms on /tf (velocities from
  // successive poses, in the robot frame).
  std::vector<Odometry> from_tf;
  if (!r.with_odometry && reader.has_topic(topics.tf)) {
    reader.read_transforms(topics.tf, [&](const rosbag_io::Transform& t) {
      if (t.parent != "odom" || t.child != "base_link") return;
      Odometry o;
      o.stamp_ns = t.stamp_ns;
      o.x_m = t.x;
      o.y_m = t.y;
      o.yaw_rad = std::atan2(2.0 * (t.qw * t.qz + t.qx * t.qy), 1.0 - 2.0 * (t.qy * t.qy + t.qz * t.qz));
      if (!from_tf.empty() && o.stamp_ns <= from_tf.back().stamp_ns) return;  // repeated or out of order
      from_tf.push_back(o);
    });
    for (std::size_t i = 1; i < from_tf.size(); ++i) {
      Odometry& o = from_tf[i];
      const Odometry& prev = from_tf[i - 1];
      const double dt = static_cast<double>(o.stamp_ns - prev.stamp_ns) * 1e-9;
      const double dx = o.x_m - prev.x_m, dy = o.y_m - prev.y_m;
      o.has_velocity = true;
      o.forward_mps = (std::cos(prev.yaw_rad) * dx + std::sin(prev.yaw_rad) * dy) / dt;
      o.left_mps = (-std::sin(prev.yaw_rad) * dx + std::cos(prev.yaw_rad) * dy) / dt;
      o.yaw_rate_radps = std::remainder(o.yaw_rad - prev.yaw_rad, 2.0 * M_PI) / dt;
    }
    r.odometry_from_tf = !from_tf.empty();
  }
  if (r.with_odometry || r.odometry_from_tf) {
    std::ofstream csv(csv_path, std::ios::binary | std::ios::trunc);
    if (!csv) throw std::runtime_error(csv_path.string() + ": cannot create");
    csv << sim::kOdometryCsvHeader;
    if (r.with_odometry) {
      TimeNs last_ns = 0;
      r.odometry = reader.read_odometry(topics.odometry, [&](const Odometry& o) {
        r.out_of_order_odometry += o.stamp_ns < last_ns;
        last_ns = std::max(last_ns, o.stamp_ns);
        csv << sim::odometry_csv_line(o);
      });
    }
    for (const Odometry& o : from_tf) csv << sim::odometry_csv_line(o);
    if (r.odometry_from_tf) r.odometry = from_tf.size();
    csv.close();
    if (!csv) throw std::runtime_error(csv_path.string() + ": write failed");
  } else {
    std::error_code ec;
    fs::remove(csv_path, ec);  // an earlier import's odometry is not this bag's
  }
  r.laser_scans = write_records(fs::path(dir) / "laser_scans.bin", r.with_laser_scans, encode_laser_scan_file_header(),
                                [&](const std::function<void(std::vector<std::uint8_t>&)>& emit) {
                                  std::vector<std::uint8_t> bytes;
                                  TimeNs last_ns = 0;
                                  return reader.read_laser_scans(topics.laser_scan, [&](const LaserScan& scan) {
                                    r.out_of_order_scans += scan.first_step_ns < last_ns;
                                    last_ns = std::max(last_ns, scan.first_step_ns);
                                    bytes.clear();
                                    append_laser_scan_record(scan, bytes);
                                    emit(bytes);
                                  });
                                });
  r.depth_frames = write_records(fs::path(dir) / "depth_frames.bin", r.with_depth, encode_depth_frame_file_header(),
                                 [&](const std::function<void(std::vector<std::uint8_t>&)>& emit) {
                                   std::vector<std::uint8_t> bytes;
                                   TimeNs last_ns = 0;
                                   return reader.read_depth_images(topics.depth, topics.camera_info,
                                                                   [&](const DepthImage& frame) {
                                                                     r.out_of_order_depth += frame.stamp_ns < last_ns;
                                                                     last_ns = std::max(last_ns, frame.stamp_ns);
                                                                     bytes.clear();
                                                                     append_depth_frame_record(frame, bytes);
                                                                     emit(bytes);
                                                                   });
                                 });
  // The sensors' mounts from tf_static (and tf, for mounts a robot_state_publisher repeats there).
  RecordingMounts mounts;
  std::map<std::string, rosbag_io::Transform> parent_of;  // child frame -> its first transform
  for (const std::string& topic : {topics.tf_static, topics.tf}) {
    if (!reader.has_topic(topic)) continue;
    reader.read_transforms(topic, [&](const rosbag_io::Transform& t) { parent_of.try_emplace(t.child, t); });
  }
  const auto to_base = [&](std::string frame) -> std::optional<Eigen::Isometry3d> {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int depth = 0; depth < 16 && !frame.empty(); ++depth) {
      if (frame == "base_link") return t;
      const auto it = parent_of.find(frame);
      if (it == parent_of.end()) return std::nullopt;
      const rosbag_io::Transform& e = it->second;
      Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
      step.translate(Eigen::Vector3d(e.x, e.y, e.z));
      step.rotate(Eigen::Quaterniond(e.qw, e.qx, e.qy, e.qz).normalized());
      t = step * t;
      frame = e.parent;
    }
    return std::nullopt;
  };
  if (const auto t = to_base(reader.first_frame_id(r.from_points ? topics.points : topics.vlp16))) {
    mounts.vlp16 = mount_pose(*t);
    r.mounts.push_back("vlp16");
  }
  if (r.with_laser_scans) {
    if (const auto t = to_base(reader.first_frame_id(topics.laser_scan))) {
      mounts.hokuyo = mount_pose(*t);
      r.mounts.push_back("hokuyo");
    }
  }
  if (r.with_depth) {
    if (const auto t = to_base(reader.first_frame_id(topics.depth))) {
      // The image's frame is the optical one (x right, y down, z forward): the mount is the body's.
      mounts.xtion = mount_pose(Eigen::Isometry3d(*t * Eigen::Isometry3d(kBodyOptical).inverse()));
      r.mounts.push_back("xtion");
    }
  }
  write_recording_mounts(dir, mounts);
  if (!quiet && r.packets >= 20000) std::fprintf(stderr, "\n");
  return r;
}

}  // namespace

BagImport import_bag(const std::string& bag, const std::string& dir, const BagTopics& topics, bool quiet) {
  bool writing = false;
  try {
    return import_files(bag, dir, topics, quiet, writing);
  } catch (...) {
    // A bag that fails half way leaves no half recording behind.
    if (!writing) throw;
    std::error_code ec;
    for (const char* file : {"vlp16.pcap", "revolutions.bin", "odom.csv", "laser_scans.bin", "depth_frames.bin", "mounts.yaml"})
      fs::remove(fs::path(dir) / file, ec);
    throw;
  }
}

void BagTopicOptions::add(CLI::App& app, CLI::Option* bag_option) {
  const auto option = [&](const char* name, std::string& value, const std::string& what) {
    CLI::Option* o = app.add_option(name, value, what);
    if (bag_option != nullptr) o->needs(bag_option);
    return o;
  };
  const auto fallback = [](const char* key, const char* builtin) {
    return std::string("; default: the configuration's ") + key + ", " + builtin;
  };
  vlp16_ = option("--vlp16-topic", topics_.vlp16,
                  "the bag's VLP-16 packets (velodyne_msgs/VelodyneScan" +
                      fallback("bag.vlp16_topic", rosbag_io::kDefaultVlp16Topic) + ")");
  points_ = option("--points-topic", topics_.points,
                   "the bag's VLP-16 points (sensor_msgs/PointCloud2: fields x, y, z; intensity, ring, time when "
                   "present), used when the bag has no packets or when named" +
                       fallback("bag.points_topic", rosbag_io::kDefaultPointsTopic));
  odometry_ = option("--odom-topic", topics_.odometry,
                     "the bag's odometry (nav_msgs/Odometry, used when the bag has it" +
                         fallback("bag.odometry_topic", rosbag_io::kDefaultOdometryTopic) + ")");
  laser_scan_ = option("--scan-topic", topics_.laser_scan,
                       "the bag's 2D LiDAR (sensor_msgs/LaserScan, for --mode 3d+2d and all, used when the bag has it" +
                           fallback("bag.scan_topic", rosbag_io::kDefaultLaserScanTopic) + ")");
  depth_ = option("--depth-topic", topics_.depth,
                  "the bag's depth images (sensor_msgs/Image 16UC1 or 32FC1, for --mode 3d+rgbd and all, used when "
                  "the bag has them" +
                      fallback("bag.depth_topic", rosbag_io::kDefaultDepthTopic) + ")");
  camera_info_ = option("--camera-info-topic", topics_.camera_info,
                        "the depth images' sensor_msgs/CameraInfo" +
                            fallback("bag.camera_info_topic", rosbag_io::kDefaultCameraInfoTopic));
}

BagTopics BagTopicOptions::topics(const daemon::BagConfig& config) const {
  // The command line's, else the configuration's; named in either (not the built-in default):
  // required.
  const auto pick = [](const CLI::Option* o, const std::string& cli, const std::string& configured,
                       const char* builtin, bool* required) {
    const bool named = o != nullptr && o->count() > 0;
    if (required != nullptr) *required = named || configured != builtin;
    return named ? cli : configured;
  };
  BagTopics t;
  t.vlp16 = pick(vlp16_, topics_.vlp16, config.vlp16_topic, rosbag_io::kDefaultVlp16Topic, &t.vlp16_required);
  t.points = pick(points_, topics_.points, config.points_topic, rosbag_io::kDefaultPointsTopic, &t.points_required);
  t.odometry = pick(odometry_, topics_.odometry, config.odometry_topic, rosbag_io::kDefaultOdometryTopic,
                    &t.odometry_required);
  t.laser_scan = pick(laser_scan_, topics_.laser_scan, config.scan_topic, rosbag_io::kDefaultLaserScanTopic,
                      &t.laser_scan_required);
  t.depth = pick(depth_, topics_.depth, config.depth_topic, rosbag_io::kDefaultDepthTopic, &t.depth_required);
  t.camera_info = pick(camera_info_, topics_.camera_info, config.camera_info_topic, rosbag_io::kDefaultCameraInfoTopic,
                       nullptr);
  t.tf = config.tf_topic;
  t.tf_static = config.tf_static_topic;
  return t;
}

std::string describe(const BagImport& r, const std::string& bag, const BagTopics& topics, const std::string& dir) {
  std::string mounts;
  for (const std::string& m : r.mounts) mounts += (mounts.empty() ? "" : ", ") + m;
  char line[1024];
  char vlp16[256];
  if (r.from_points)
    std::snprintf(vlp16, sizeof vlp16, "%llu VLP-16 points in %llu revolutions (PointCloud2) from %s",
                  static_cast<unsigned long long>(r.packets), static_cast<unsigned long long>(r.scans),
                  topics.points.c_str());
  else
    std::snprintf(vlp16, sizeof vlp16, "%llu VLP-16 packets in %llu scans from %s",
                  static_cast<unsigned long long>(r.packets), static_cast<unsigned long long>(r.scans),
                  topics.vlp16.c_str());
  std::snprintf(line, sizeof line,
                "%s: %s, %llu odometry messages from %s, %llu laser scans "
                "from %s, %llu depth images from %s, mounts from tf: %s -> %s",
                bag.c_str(), vlp16, static_cast<unsigned long long>(r.odometry),
                r.with_odometry ? topics.odometry.c_str() : r.odometry_from_tf ? (topics.tf + " (odom -> base_link)").c_str() : "(none)",
                static_cast<unsigned long long>(r.laser_scans),
                r.with_laser_scans ? topics.laser_scan.c_str() : "(none)",
                static_cast<unsigned long long>(r.depth_frames), r.with_depth ? topics.depth.c_str() : "(none)",
                mounts.empty() ? "(none)" : mounts.c_str(), dir.c_str());
  std::string text = line;
  // Header stamps that go back: kept in bag order; MOTL counts them downstream (the VLP-16 stream
  // drops reordered packets, the tracker's merger counts late frames).
  std::string late;
  const auto add = [&](std::uint64_t n, const char* what) {
    if (n > 0) late += (late.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  add(r.out_of_order_packets, "VLP-16 packets");
  add(r.out_of_order_odometry, "odometry messages");
  add(r.out_of_order_scans, "laser scans");
  add(r.out_of_order_depth, "depth images");
  if (!late.empty()) text += "; stamped earlier than the message before them: " + late;
  return text;
}

rosbag_io::Compression compression_from_name(const std::string& name) {
  if (name == "none") return rosbag_io::Compression::kNone;
  if (name == "lz4") return rosbag_io::Compression::kLz4;
  if (name == "bz2") return rosbag_io::Compression::kBz2;
  throw std::invalid_argument("compression '" + name + "' (none, lz4 or bz2)");
}

BagExport export_recording(const std::string& dir, const std::string& out, const BagTopics& topics,
                           rosbag_io::Compression compression, bool quiet, bool as_points) {
  const fs::path pcap_path = fs::path(dir) / "vlp16.pcap";
  if (!fs::exists(pcap_path)) throw std::runtime_error(pcap_path.string() + ": missing (not a recording directory?)");
  const fs::path odom_path = fs::path(dir) / "odom.csv";
  const std::vector<Odometry> odometry = fs::exists(odom_path) ? read_odometry_csv(odom_path) : std::vector<Odometry>{};
  const std::string tmp = out + ".tmp";
  BagExport r;
  r.as_points = as_points;
  TimeNs first_stamp_ns = 0;
  {
    rosbag_io::BagWriter bag(tmp, compression);
    PcapSource source(PcapSourceOptions{pcap_path.string(), {vlp16::kDefaultDataPort}});
    std::vector<rosbag_io::Vlp16Packet> scan;
    std::size_t next_odometry = 0;
    const auto flush = [&] {
      // Odometry up to the scan's stamp goes first: the bag stays in time order.
      while (next_odometry < odometry.size() && odometry[next_odometry].stamp_ns <= scan.back().stamp_ns)
        bag.write_odometry(topics.odometry, odometry[next_odometry++], "odom", "base_link");
      bag.write_vlp16_scan(topics.vlp16, scan, "velodyne");
      ++r.scans;
      scan.clear();
    };
    if (as_points) {
      // Each revolution as MOTL decodes it, as velodyne_pointcloud would publish it.
      auto revolutions = open_recording(dir, false);
      LabelledRevolution rev;
      while (revolutions->next(rev)) {
        if (r.scans == 0) first_stamp_ns = rev.revolution.start_ns;
        while (next_odometry < odometry.size() && odometry[next_odometry].stamp_ns <= rev.revolution.start_ns)
          bag.write_odometry(topics.odometry, odometry[next_odometry++], "odom", "base_link");
        bag.write_point_cloud(topics.points, rev.revolution, "velodyne");
        ++r.scans;
        r.packets += rev.revolution.points.size();
      }
    }
    Datagram d;
    while (!as_points && source.read(d, std::chrono::milliseconds(0)) == ReadResult::kDatagram) {
      if (d.size != rosbag_io::kVlp16PacketBytes) continue;  // position packets: not in VelodyneScan
      rosbag_io::Vlp16Packet p;
      p.stamp_ns = d.host_stamp_ns;
      if (r.packets == 0) first_stamp_ns = p.stamp_ns;
      std::copy(d.bytes.begin(), d.bytes.begin() + static_cast<std::ptrdiff_t>(d.size), p.bytes.begin());
      scan.push_back(p);
      ++r.packets;
      if (scan.size() == rosbag_io::kPacketsPerScan) flush();
    }
    if (!scan.empty()) flush();
    for (; next_odometry < odometry.size(); ++next_odometry)
      bag.write_odometry(topics.odometry, odometry[next_odometry], "odom", "base_link");
    r.odometry = odometry.size();
    // The sensors' mounts, once, as robot_state_publisher latches them on tf_static.
    const RecordingMounts mounts = read_recording_mounts(dir);
    std::vector<rosbag_io::Transform> transforms;
    if (mounts.vlp16) transforms.push_back(transform_of(mount_transform(*mounts.vlp16), "velodyne", first_stamp_ns));
    if (mounts.hokuyo && RecordedScans::exists(dir))
      transforms.push_back(transform_of(mount_transform(*mounts.hokuyo), "laser", first_stamp_ns));
    const std::optional<CameraMount> camera = recording_xtion_mount(dir);
    if (camera && RecordedDepth::exists(dir)) {
      const sim::MountPose body{camera->x_m, camera->y_m, camera->z_m, camera->roll_rad, camera->pitch_rad, camera->yaw_rad};
      transforms.push_back(transform_of(mount_transform(body) * Eigen::Isometry3d(kBodyOptical),
                                        "camera_depth_optical_frame", first_stamp_ns));
    }
    if (!transforms.empty()) bag.write_transforms(topics.tf_static, transforms, first_stamp_ns);
    r.transforms = transforms.size();
    // The 2D LiDAR's scans as the recording has them (hokuyo.scip decoded as motld would).
    if (RecordedScans::exists(dir)) {
      RecordedScans recorded(dir);
      LaserScan laser;
      while (recorded.next(laser)) {
        bag.write_laser_scan(topics.laser_scan, laser, "laser");
        ++r.laser_scans;
      }
    }
    // The depth frames on the host timeline, as `motl run` reads them.
    if (RecordedDepth::exists(dir)) {
      RecordedDepth recorded(dir);
      DepthImage frame;
      while (recorded.next(frame)) {
        bag.write_depth_image(topics.depth, topics.camera_info, frame, "camera_depth_optical_frame");
        if (++r.depth_frames % 300 == 0 && !quiet)
          std::fprintf(stderr, "\r%s: %llu depth frames", out.c_str(), static_cast<unsigned long long>(r.depth_frames));
      }
      if (!quiet && r.depth_frames >= 300) std::fprintf(stderr, "\n");
    }
    bag.close();
  }
  fs::rename(tmp, out);
  return r;
}

std::string describe(const BagExport& r, const std::string& dir, const BagTopics& topics, const std::string& out) {
  char line[1024];
  std::snprintf(line, sizeof line,
                "%s: %llu VLP-16 %s in %llu %s on %s, %llu odometry messages on %s, %llu laser scans on %s, "
                "%llu depth images on %s, %llu sensor mounts on %s -> %s",
                dir.c_str(), static_cast<unsigned long long>(r.packets), r.as_points ? "points" : "packets",
                static_cast<unsigned long long>(r.scans), r.as_points ? "PointCloud2s" : "scans",
                r.as_points ? topics.points.c_str() : topics.vlp16.c_str(), static_cast<unsigned long long>(r.odometry),
                topics.odometry.c_str(),
                static_cast<unsigned long long>(r.laser_scans), topics.laser_scan.c_str(),
                static_cast<unsigned long long>(r.depth_frames), topics.depth.c_str(),
                static_cast<unsigned long long>(r.transforms), topics.tf_static.c_str(), out.c_str());
  return line;
}

}  // namespace motl::tools
