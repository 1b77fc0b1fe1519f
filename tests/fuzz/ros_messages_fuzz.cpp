// ROS1 messages as serialized bytes through the decoders BagReader uses (ros_messages.hpp): the
// first byte chooses VelodyneScan, LaserScan, CameraInfo, depth Image, PointCloud2, TFMessage or
// a header's frame_id; the rest is the message. A message is refused with BagError, or decoded
// into values the reader promises: whole packets that fill the message, ranges within their
// limits or NaN, a camera's K, an image of its own size, finite points on rings 0..15, unit
// quaternions.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "motl/drivers/ros_messages.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace r = motl::rosbag_io;
  if (size < 1) return 0;
  const std::vector<std::uint8_t> bytes(data + 1, data + size);
  try {
    switch (data[0] % 7) {
      case 0: {
        std::size_t packets = 0;
        r::decode_velodyne_scan(bytes, [&](const r::Vlp16Packet&) { ++packets; });
        check(bytes.size() >= packets * (8 + r::kVlp16PacketBytes) + 20);
        break;
      }
      case 1: {
        motl::LaserScan scan;
        r::decode_laser_scan(bytes, scan);
        for (const float range : scan.range_m)
          check(std::isnan(range) || (range >= scan.min_range_m && range <= scan.max_range_m));
        check(scan.intensity.empty() || scan.intensity.size() == scan.range_m.size());
        break;
      }
      case 2: {
        const r::CameraInfo info = r::decode_camera_info(bytes);
        check(info.k.fx > 0.0 && info.k.fy > 0.0 && std::isfinite(info.k.fx) && std::isfinite(info.k.fy));
        break;
      }
      case 3: {
        motl::DepthImage frame;
        r::decode_depth_image(bytes, frame);
        check(frame.width >= 1 && frame.width <= 4096 && frame.height >= 1 && frame.height <= 4096);
        check(frame.depth_mm.size() == static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height));
        break;
      }
      case 4: {
        motl::Revolution rev;
        r::decode_point_cloud(bytes, rev);
        for (const motl::LidarPoint& p : rev.points) {
          check(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) && p.ring <= 15);
          check(p.stamp_ns >= rev.start_ns && p.stamp_ns <= rev.end_ns);
        }
        check(rev.completeness >= 0.0 && rev.completeness <= 1.0);
        break;
      }
      case 5:
        r::decode_transforms(bytes, [](const r::Transform& t) {
          check(std::abs(std::sqrt(t.qx * t.qx + t.qy * t.qy + t.qz * t.qz + t.qw * t.qw) - 1.0) < 1e-3);
        });
        break;
      default:
        r::decode_frame_id(bytes);
        break;
    }
  } catch (const r::BagError&) {
  }
  return 0;
}
