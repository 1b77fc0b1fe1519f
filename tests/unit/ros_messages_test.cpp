// ROS messages from their serialized bytes (drivers/include/motl/drivers/ros_messages.hpp): the
// PointCloud2 cases fuzz_ros_messages found, a field offset that wrapped round in 32 bits and a
// FLOAT64 coordinate beyond a float's range, beside a cloud read as it should be.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "motl/drivers/ros_messages.hpp"

namespace motl::rosbag_io {
namespace {

using Bytes = std::vector<std::uint8_t>;

void u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void str(Bytes& b, const std::string& s) {
  u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}
template <typename T>
void raw(Bytes& b, T v) {
  std::uint8_t bytes[sizeof v];
  std::memcpy(bytes, &v, sizeof v);
  for (const std::uint8_t byte : bytes) b.push_back(byte);
}

struct Field {
  std::string name;
  std::uint32_t offset;
  std::uint8_t datatype;  // 7 FLOAT32, 8 FLOAT64
};

// A 1 x n cloud stamped at 100 s with `fields` and `points` (point_step bytes each).
Bytes cloud(const std::vector<Field>& fields, std::uint32_t point_step, const Bytes& points) {
  Bytes b;
  u32(b, 1);    // seq
  u32(b, 100);  // stamp
  u32(b, 0);
  str(b, "velodyne");
  u32(b, 1);  // height
  u32(b, static_cast<std::uint32_t>(points.size() / point_step));
  u32(b, static_cast<std::uint32_t>(fields.size()));
  for (const Field& f : fields) {
    str(b, f.name);
    u32(b, f.offset);
    b.push_back(f.datatype);
    u32(b, 1);
  }
  b.push_back(0);  // little-endian
  u32(b, point_step);
  u32(b, static_cast<std::uint32_t>(points.size()));  // row_step
  u32(b, static_cast<std::uint32_t>(points.size()));
  b.insert(b.end(), points.begin(), points.end());
  b.push_back(1);  // is_dense
  return b;
}

const std::vector<Field> kXyz64 = {{"x", 0, 8}, {"y", 8, 8}, {"z", 16, 8}};

Bytes point64(double x, double y, double z) {
  Bytes b;
  raw(b, x);
  raw(b, y);
  raw(b, z);
  return b;
}

TEST(RosMessagesTest, ACloudGivesItsPointsOnTheirRings) {
  Bytes points = point64(3.0, 4.0, 0.0);
  for (const std::uint8_t byte : point64(0.0, 10.0, 10.0 * std::tan(15.0 * M_PI / 180.0))) points.push_back(byte);
  Revolution rev;
  decode_point_cloud(cloud(kXyz64, 24, points), rev);
  ASSERT_EQ(rev.points.size(), 2u);
  EXPECT_FLOAT_EQ(rev.points[0].x_m, 3.0f);
  EXPECT_FLOAT_EQ(rev.points[0].y_m, 4.0f);
  EXPECT_EQ(rev.points[0].ring, 8);   // 0 degrees
  EXPECT_EQ(rev.points[1].ring, 15);  // +15 degrees
  EXPECT_EQ(rev.start_ns, 100'000'000'000);
}

// Found by fuzz_ros_messages: z = 1.3e64 as FLOAT64 became an infinite float point.
TEST(RosMessagesTest, CoordinatesBeyondAKilometreAreNoReturns) {
  Bytes points = point64(3.0, 1.0, -1.2958e64);
  for (const double x : {1.0e3 + 1.0, 1.0e300, 999.0}) {
    for (const std::uint8_t byte : point64(x, 0.0, 0.0)) points.push_back(byte);
  }
  Revolution rev;
  decode_point_cloud(cloud(kXyz64, 24, points), rev);
  ASSERT_EQ(rev.points.size(), 1u);
  EXPECT_FLOAT_EQ(rev.points[0].x_m, 999.0f);
  for (const LidarPoint& p : rev.points) EXPECT_TRUE(std::isfinite(p.x_m) && std::isfinite(p.z_m));
}

// Found by fuzz_ros_messages: an offset near 2^32 plus the field's size wrapped round to a small
// end of the fields, so the check passed and the read went 4 GiB past the data.
TEST(RosMessagesTest, AFieldOffsetNearTwoToThe32IsRefused) {
  std::vector<Field> fields = kXyz64;
  fields.push_back({"intensity", 0xFFFFFFFEu, 7});
  Revolution rev;
  try {
    decode_point_cloud(cloud(fields, 24, point64(3.0, 4.0, 0.0)), rev);
    FAIL() << "accepted a field at offset 0xFFFFFFFE in 24-byte points";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("point_step 24"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace motl::rosbag_io
