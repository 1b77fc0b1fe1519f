#include "motl/drivers/odometry_codec.hpp"

#include <cmath>
#include <cstring>

#include "byte_io.hpp"

namespace motl::odometry {
namespace {

constexpr std::uint8_t kMagic[4] = {'M', 'O', 'D', 'O'};
constexpr std::size_t kVersionAt = 4, kFlagsAt = 5, kReserved16At = 6, kSequenceAt = 8, kReserved32At = 12,
                      kStampAt = 16, kXAt = 24, kYAt = 32, kYawAt = 40, kForwardAt = 48, kLeftAt = 52,
                      kYawRateAt = 56, kReservedTailAt = 60;

std::uint64_t read_le64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(detail::read_le32(p)) |
         (static_cast<std::uint64_t>(detail::read_le32(p + 4)) << 32);
}
void write_le64(std::uint8_t* p, std::uint64_t v) {
  detail::write_le32(p, static_cast<std::uint32_t>(v & 0xFFFFFFFFu));
  detail::write_le32(p + 4, static_cast<std::uint32_t>(v >> 32));
}
double read_f64(const std::uint8_t* p) {
  const std::uint64_t bits = read_le64(p);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
float read_f32(const std::uint8_t* p) {
  const std::uint32_t bits = detail::read_le32(p);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
void write_f64(std::uint8_t* p, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof v);
  write_le64(p, bits);
}
void write_f32(std::uint8_t* p, float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof v);
  detail::write_le32(p, bits);
}

}  // namespace

const char* to_string(DecodeError error) {
  switch (error) {
    case DecodeError::kNone: return "none";
    case DecodeError::kWrongSize: return "wrong_size";
    case DecodeError::kBadMagic: return "bad_magic";
    case DecodeError::kBadVersion: return "bad_version";
    case DecodeError::kBadFlags: return "bad_flags";
    case DecodeError::kBadReserved: return "bad_reserved";
    case DecodeError::kBadStamp: return "bad_stamp";
    case DecodeError::kNonFinite: return "non_finite";
  }
  return "unknown";
}

std::array<std::uint8_t, kDatagramBytes> encode(const Odometry& o, std::uint32_t sequence) {
  std::array<std::uint8_t, kDatagramBytes> b{};
  std::memcpy(b.data(), kMagic, sizeof kMagic);
  b[kVersionAt] = kVersion;
  b[kFlagsAt] = o.has_velocity ? kFlagVelocity : 0;
  detail::write_le32(b.data() + kSequenceAt, sequence);
  write_le64(b.data() + kStampAt, static_cast<std::uint64_t>(o.stamp_ns));
  write_f64(b.data() + kXAt, o.x_m);
  write_f64(b.data() + kYAt, o.y_m);
  write_f64(b.data() + kYawAt, o.yaw_rad);
  if (o.has_velocity) {
    write_f32(b.data() + kForwardAt, static_cast<float>(o.forward_mps));
    write_f32(b.data() + kLeftAt, static_cast<float>(o.left_mps));
    write_f32(b.data() + kYawRateAt, static_cast<float>(o.yaw_rate_radps));
  }
  return b;
}

DecodeError decode(const std::uint8_t* b, std::size_t size, Datagram& out) {
  if (b == nullptr || size != kDatagramBytes) return DecodeError::kWrongSize;
  if (std::memcmp(b, kMagic, sizeof kMagic) != 0) return DecodeError::kBadMagic;
  if (b[kVersionAt] != kVersion) return DecodeError::kBadVersion;
  const std::uint8_t flags = b[kFlagsAt];
  if ((flags & ~kFlagVelocity) != 0) return DecodeError::kBadFlags;
  if (detail::read_le16(b + kReserved16At) != 0 || detail::read_le32(b + kReserved32At) != 0 ||
      detail::read_le32(b + kReservedTailAt) != 0) {
    return DecodeError::kBadReserved;
  }
  const auto stamp_ns = static_cast<TimeNs>(read_le64(b + kStampAt));
  if (stamp_ns <= 0) return DecodeError::kBadStamp;
  Datagram d;
  d.sequence = detail::read_le32(b + kSequenceAt);
  d.odometry.stamp_ns = stamp_ns;
  d.odometry.x_m = read_f64(b + kXAt);
  d.odometry.y_m = read_f64(b + kYAt);
  d.odometry.yaw_rad = read_f64(b + kYawAt);
  if (!std::isfinite(d.odometry.x_m) || !std::isfinite(d.odometry.y_m) || !std::isfinite(d.odometry.yaw_rad)) {
    return DecodeError::kNonFinite;
  }
  if ((flags & kFlagVelocity) != 0) {
    d.odometry.has_velocity = true;
    d.odometry.forward_mps = read_f32(b + kForwardAt);
    d.odometry.left_mps = read_f32(b + kLeftAt);
    d.odometry.yaw_rate_radps = read_f32(b + kYawRateAt);
    if (!std::isfinite(d.odometry.forward_mps) || !std::isfinite(d.odometry.left_mps) ||
        !std::isfinite(d.odometry.yaw_rate_radps)) {
      return DecodeError::kNonFinite;
    }
  }
  out = d;
  return DecodeError::kNone;
}

}  // namespace motl::odometry
