// ROS1 messages from their serialized bytes (drivers/include/motl/drivers/ros_messages.hpp).
#include "motl/drivers/ros_messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "motl/core/revolution_codec.hpp"

namespace motl::rosbag_io {
namespace {

// Little-endian reading of a serialized message, with bounds checked.
class Cursor {
 public:
  explicit Cursor(const std::vector<std::uint8_t>& b) : b_(b) {}
  std::uint32_t u32() {
    need(4);
    const std::uint32_t v = static_cast<std::uint32_t>(b_[at_]) | static_cast<std::uint32_t>(b_[at_ + 1]) << 8 |
                            static_cast<std::uint32_t>(b_[at_ + 2]) << 16 | static_cast<std::uint32_t>(b_[at_ + 3]) << 24;
    at_ += 4;
    return v;
  }
  float f32() {
    const std::uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::uint8_t u8() { return *take(1); }
  double f64() {
    const std::uint64_t lo = u32();
    const std::uint64_t bits = lo | static_cast<std::uint64_t>(u32()) << 32;
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::string string() {
    const std::uint32_t n = u32();
    const auto* p = reinterpret_cast<const char*>(take(n));
    return std::string(p, n);
  }
  TimeNs time() {
    const std::uint32_t sec = u32();
    const std::uint32_t nsec = u32();
    if (nsec >= 1'000'000'000u) throw BagError("a time with " + std::to_string(nsec) + " ns in its nanoseconds field");
    return static_cast<TimeNs>(sec) * kNsPerS + nsec;
  }
  void skip(std::size_t n) {
    need(n);
    at_ += n;
  }
  const std::uint8_t* take(std::size_t n) {
    need(n);
    const std::uint8_t* p = b_.data() + at_;
    at_ += n;
    return p;
  }
  std::size_t left() const { return b_.size() - at_; }

 private:
  void need(std::size_t n) const {
    if (b_.size() - at_ < n)
      throw BagError("message ends after " + std::to_string(b_.size()) + " bytes, " + std::to_string(n) +
                     " more expected at byte " + std::to_string(at_));
  }
  const std::vector<std::uint8_t>& b_;
  std::size_t at_ = 0;
};

// sensor_msgs/PointField datatypes (INT8 = 1 ... FLOAT64 = 8) and their sizes (0: not a type).
constexpr std::uint8_t kFloat32 = 7, kFloat64 = 8;
std::size_t field_size(std::uint8_t datatype) {
  static constexpr std::size_t kSizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return datatype < 9 ? kSizes[datatype] : 0;
}

// One field value as a double.
double field_value(const std::uint8_t* p, std::uint8_t datatype, bool big_endian) {
  std::uint8_t b[8];
  const std::size_t n = field_size(datatype);
  for (std::size_t i = 0; i < n; ++i) b[i] = big_endian ? p[n - 1 - i] : p[i];
  switch (datatype) {
    case 1: return static_cast<std::int8_t>(b[0]);
    case 2: return b[0];
    case 3: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case 4: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case 5: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case 6: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case 7: { float v; std::memcpy(&v, b, 4); return v; }
    default: { double v; std::memcpy(&v, b, 8); return v; }
  }
}

// Farther points are no returns of a VLP-16 (100 m range): a cloud's FLOAT64 coordinates are
// read up to here, so that they fit the float points.
constexpr double kMaxPointRangeM = 1000.0;

}  // namespace

void decode_velodyne_scan(const std::vector<std::uint8_t>& bytes, const std::function<void(const Vlp16Packet&)>& sink) {
  Cursor c(bytes);
  c.u32();          // header.seq
  c.time();         // header.stamp
  c.skip(c.u32());  // header.frame_id
  const std::uint32_t count = c.u32();
  if (static_cast<std::uint64_t>(count) * (8 + kVlp16PacketBytes) > c.left())
    throw BagError("claims " + std::to_string(count) + " packets in " + std::to_string(c.left()) + " bytes");
  Vlp16Packet packet;
  for (std::uint32_t i = 0; i < count; ++i) {
    packet.stamp_ns = c.time();
    std::memcpy(packet.bytes.data(), c.take(kVlp16PacketBytes), kVlp16PacketBytes);
    sink(packet);
  }
  if (c.left() != 0) throw BagError(std::to_string(c.left()) + " bytes after the last packet");
}

void decode_laser_scan(const std::vector<std::uint8_t>& bytes, LaserScan& scan) {
  Cursor c(bytes);
  scan.sequence = c.u32();
  scan.first_step_ns = c.time();
  c.skip(c.u32());  // frame_id
  const float angle_min = c.f32();
  c.f32();  // angle_max: angle_min + (n - 1) * increment
  const float increment = c.f32();
  const float time_increment = c.f32();
  c.f32();  // scan_time
  scan.min_range_m = c.f32();
  scan.max_range_m = c.f32();
  if (!std::isfinite(angle_min) || !std::isfinite(increment) || increment == 0.0f || !std::isfinite(time_increment) ||
      time_increment < 0.0f || time_increment > 1.0f || !(scan.min_range_m >= 0.0f) ||
      !(scan.max_range_m > scan.min_range_m))
    throw BagError("a scan's geometry is not usable (angle_min " + std::to_string(angle_min) + ", increment " +
                   std::to_string(increment) + ", time_increment " + std::to_string(time_increment) + ", range " +
                   std::to_string(scan.min_range_m) + ".." + std::to_string(scan.max_range_m) + ")");
  scan.first_angle_rad = angle_min;
  scan.angle_increment_rad = increment;
  scan.step_period_ns = static_cast<TimeNs>(std::llround(static_cast<double>(time_increment) * 1e9));
  const std::uint32_t ranges = c.u32();
  if (static_cast<std::uint64_t>(ranges) * 4 > c.left())
    throw BagError("claims " + std::to_string(ranges) + " ranges in " + std::to_string(c.left()) + " bytes");
  scan.range_m.resize(ranges);
  for (float& r : scan.range_m) {
    r = c.f32();
    if (!std::isfinite(r) || r < scan.min_range_m || r > scan.max_range_m) r = std::numeric_limits<float>::quiet_NaN();
  }
  const std::uint32_t intensities = c.u32();
  if (intensities != 0 && intensities != ranges)
    throw BagError(std::to_string(intensities) + " intensities for " + std::to_string(ranges) + " ranges");
  scan.intensity.resize(intensities);
  for (float& v : scan.intensity) v = c.f32();
  if (c.left() != 0) throw BagError(std::to_string(c.left()) + " bytes after the intensities");
  scan.error_code.clear();
}

CameraInfo decode_camera_info(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
  CameraInfo info;
  c.u32();
  info.stamp_ns = c.time();
  c.skip(c.u32());  // frame_id
  info.height = c.u32();
  info.width = c.u32();
  c.skip(c.u32());  // distortion_model: the depth image is used as it is
  c.skip(static_cast<std::size_t>(c.u32()) * 8);  // D
  double k[9];
  for (double& v : k) v = c.f64();
  info.k = CameraIntrinsics{k[0], k[4], k[2], k[5]};
  if (!(info.k.fx > 0.0) || !(info.k.fy > 0.0) || !std::isfinite(info.k.fx) || !std::isfinite(info.k.fy) ||
      !std::isfinite(info.k.cx) || !std::isfinite(info.k.cy))
    throw BagError("a CameraInfo whose K (fx " + std::to_string(info.k.fx) + ", fy " + std::to_string(info.k.fy) +
                   ") is not a camera's");
  return info;
}

void decode_depth_image(const std::vector<std::uint8_t>& bytes, DepthImage& frame) {
  Cursor c(bytes);
  frame.sequence = c.u32();
  frame.stamp_ns = c.time();
  c.skip(c.u32());  // frame_id
  const std::uint32_t height = c.u32();
  const std::uint32_t width = c.u32();
  const std::string encoding = c.string();
  const bool big_endian = c.u8() != 0;
  const std::uint32_t step = c.u32();
  const std::uint32_t size = c.u32();
  const bool mm = encoding == "16UC1" || encoding == "mono16";
  if (!mm && encoding != "32FC1")
    throw BagError("a depth image in " + encoding + " (MOTL reads 16UC1 millimetres and 32FC1 metres)");
  const std::size_t bytes_per_pixel = mm ? 2 : 4;
  if (width < 1 || height < 1 || width > 4096 || height > 4096 || step < width * bytes_per_pixel ||
      static_cast<std::uint64_t>(step) * height > size || size != c.left())
    throw BagError("a " + std::to_string(width) + "x" + std::to_string(height) + " " + encoding + " image with step " +
                   std::to_string(step) + " and " + std::to_string(size) + " bytes of data");
  frame.width = static_cast<int>(width);
  frame.height = static_cast<int>(height);
  frame.depth_mm.resize(static_cast<std::size_t>(width) * height);
  const std::uint8_t* data = c.take(size);
  for (std::uint32_t v = 0; v < height; ++v) {
    const std::uint8_t* row = data + static_cast<std::size_t>(v) * step;
    std::uint16_t* out = frame.depth_mm.data() + static_cast<std::size_t>(v) * width;
    for (std::uint32_t u = 0; u < width; ++u) {
      const std::uint8_t* p = row + u * bytes_per_pixel;
      if (mm) {
        out[u] = big_endian ? static_cast<std::uint16_t>(p[0] << 8 | p[1]) : static_cast<std::uint16_t>(p[1] << 8 | p[0]);
        continue;
      }
      std::uint32_t bits = big_endian ? (std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3])
                                      : (std::uint32_t{p[3]} << 24 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[1]} << 8 | p[0]);
      float metres;
      std::memcpy(&metres, &bits, sizeof metres);
      const double millimetres = std::round(static_cast<double>(metres) * 1000.0);
      out[u] = std::isfinite(metres) && millimetres >= 1.0 && millimetres <= 65535.0 ? static_cast<std::uint16_t>(millimetres)
                                                                                      : std::uint16_t{0};
    }
  }
}

void decode_point_cloud(const std::vector<std::uint8_t>& bytes, Revolution& rev) {
  Cursor c(bytes);
  c.u32();
  const TimeNs stamp_ns = c.time();
  c.skip(c.u32());  // frame_id
  const std::uint32_t height = c.u32();
  const std::uint32_t width = c.u32();
  struct Field {
    std::uint32_t offset = 0;
    std::uint8_t datatype = 0;
    bool present = false;
  };
  Field x, y, z, intensity, ring, time;
  const std::uint32_t fields = c.u32();
  if (fields > 1024) throw BagError("a cloud of " + std::to_string(fields) + " fields");
  for (std::uint32_t f = 0; f < fields; ++f) {
    const std::string name = c.string();
    Field field;
    field.offset = c.u32();
    field.datatype = c.u8();
    c.u32();  // count
    field.present = true;
    if (field_size(field.datatype) == 0) throw BagError("field " + name + " has datatype " + std::to_string(field.datatype));
    Field* slot = name == "x" ? &x : name == "y" ? &y : name == "z" ? &z : name == "intensity" ? &intensity
                : name == "ring" ? &ring : name == "time" ? &time : nullptr;
    if (slot != nullptr) *slot = field;
  }
  if (!x.present || !y.present || !z.present) throw BagError("a cloud without x, y and z fields");
  for (const Field* f : {&x, &y, &z})
    if (f->datatype != kFloat32 && f->datatype != kFloat64) throw BagError("x, y and z must be FLOAT32 or FLOAT64");
  const bool big_endian = c.u8() != 0;
  const std::uint32_t point_step = c.u32();
  const std::uint32_t row_step = c.u32();
  const std::uint32_t size = c.u32();
  // In 64 bits: an offset near 2^32 must not wrap round to a small end.
  std::uint64_t end_of_fields = 0;
  for (const Field* f : {&x, &y, &z, &intensity, &ring, &time})
    if (f->present) end_of_fields = std::max<std::uint64_t>(end_of_fields, std::uint64_t{f->offset} + field_size(f->datatype));
  if (point_step < end_of_fields || static_cast<std::uint64_t>(point_step) * width > row_step ||
      static_cast<std::uint64_t>(row_step) * height > size || size > c.left())
    throw BagError("a " + std::to_string(width) + "x" + std::to_string(height) + " cloud with point_step " +
                   std::to_string(point_step) + ", row_step " + std::to_string(row_step) + " and " +
                   std::to_string(size) + " bytes of data");
  const std::uint8_t* data = c.take(size);
  c.u8();  // is_dense
  rev.packets = 0;
  rev.lost_packets = 0;
  rev.points.clear();
  rev.points.reserve(static_cast<std::size_t>(width) * height);
  std::vector<bool> bins(360, false);
  for (std::uint32_t row = 0; row < height; ++row) {
    for (std::uint32_t col = 0; col < width; ++col) {
      const std::uint8_t* p = data + static_cast<std::size_t>(row) * row_step + static_cast<std::size_t>(col) * point_step;
      LidarPoint q;
      const double px = field_value(p + x.offset, x.datatype, big_endian);
      const double py = field_value(p + y.offset, y.datatype, big_endian);
      const double pz = field_value(p + z.offset, z.datatype, big_endian);
      // No return (not finite, or at the origin), or nothing a VLP-16 sees (nor a float holds).
      const double range2 = px * px + py * py + pz * pz;
      if (!std::isfinite(range2) || range2 < 1e-6 || range2 > kMaxPointRangeM * kMaxPointRangeM) continue;
      q.x_m = static_cast<float>(px);
      q.y_m = static_cast<float>(py);
      q.z_m = static_cast<float>(pz);
      if (intensity.present) {
        const double v = field_value(p + intensity.offset, intensity.datatype, big_endian);
        q.intensity = static_cast<std::uint8_t>(std::isfinite(v) ? std::clamp(std::lround(v), 0L, 255L) : 0);
      }
      if (ring.present) {
        const double v = field_value(p + ring.offset, ring.datatype, big_endian);
        if (!(v >= 0.0 && v <= 15.0)) throw BagError("a point of ring " + std::to_string(v) + " (a VLP-16 has 0..15)");
        q.ring = static_cast<std::uint8_t>(v);
      } else {
        const double elevation = std::atan2(pz, std::hypot(px, py)) * 180.0 / M_PI;
        q.ring = static_cast<std::uint8_t>(std::clamp(std::lround((elevation + 15.0) / 2.0), 0L, 15L));
      }
      q.stamp_ns = stamp_ns;
      if (time.present) {
        const double t = field_value(p + time.offset, time.datatype, big_endian);
        if (!std::isfinite(t) || std::abs(t) > 1.0) throw BagError("a point time of " + std::to_string(t) + " s");
        q.stamp_ns += static_cast<TimeNs>(std::llround(t * 1e9));
      }
      complete_point(q);
      bins[std::min<std::size_t>(359, static_cast<std::size_t>(q.azimuth_deg))] = true;
      rev.points.push_back(q);
    }
  }
  rev.start_ns = rev.end_ns = stamp_ns;
  if (!rev.points.empty()) {
    rev.start_ns = rev.end_ns = rev.points.front().stamp_ns;
    for (const LidarPoint& q : rev.points) {
      rev.start_ns = std::min(rev.start_ns, q.stamp_ns);
      rev.end_ns = std::max(rev.end_ns, q.stamp_ns);
    }
  }
  rev.completeness = static_cast<double>(std::count(bins.begin(), bins.end(), true)) / 360.0;
}

void decode_transforms(const std::vector<std::uint8_t>& bytes, const std::function<void(const Transform&)>& sink) {
  Cursor c(bytes);
  const std::uint32_t n = c.u32();
  if (static_cast<std::uint64_t>(n) * 72 > c.left())
    throw BagError("claims " + std::to_string(n) + " transforms in " + std::to_string(c.left()) + " bytes");
  Transform t;
  for (std::uint32_t i = 0; i < n; ++i) {
    c.u32();
    t.stamp_ns = c.time();
    t.parent = c.string();
    t.child = c.string();
    t.x = c.f64();
    t.y = c.f64();
    t.z = c.f64();
    t.qx = c.f64();
    t.qy = c.f64();
    t.qz = c.f64();
    t.qw = c.f64();
    const double norm = std::sqrt(t.qx * t.qx + t.qy * t.qy + t.qz * t.qz + t.qw * t.qw);
    if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.z) || !(std::abs(norm - 1.0) < 1e-3))
      throw BagError("transform " + t.parent + " -> " + t.child + " is not a rigid transform (quaternion norm " +
                     std::to_string(norm) + ")");
    sink(t);
  }
  if (c.left() != 0) throw BagError(std::to_string(c.left()) + " bytes after the last transform");
}

std::string decode_frame_id(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
  c.u32();
  c.time();
  return c.string();
}

}  // namespace motl::rosbag_io
