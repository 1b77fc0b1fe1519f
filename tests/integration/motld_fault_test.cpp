// Hostile input at motld's network boundaries, over real sockets: garbage, oversize and
// misdirected datagrams on the VLP-16 ports and malformed odometry. Each must be a counted drop
// in /status, never a crash, and motld must still stop cleanly.

#include <signal.h>

#include <array>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "motl/drivers/odometry_codec.hpp"
#include "process_util.hpp"

namespace {

using namespace motl::test;

TEST(MotldFaultTest, CountsEveryHostileDatagramAndKeepsRunning) {
  const fs::path dir = make_temp_dir("motl-fault");
  ASSERT_FALSE(dir.empty());
  const fs::path ready = dir / "ready";
  const pid_t motld = spawn(motld_command(MOTLD_PATH, dir, ready), dir / "motld.out", dir / "motld.err");
  ASSERT_GT(motld, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(20))) << read_text(dir / "motld.err");
  auto ports = read_key_values(ready);
  const auto data_port = static_cast<std::uint16_t>(std::stoi(ports["vlp16_port"]));
  const auto position_port = static_cast<std::uint16_t>(std::stoi(ports["vlp16_position_port"]));
  const auto odometry_port = static_cast<std::uint16_t>(std::stoi(ports["odometry_port"]));
  const auto status_port = static_cast<std::uint16_t>(std::stoi(ports["status_port"]));

  std::mt19937 rng(7);
  std::vector<std::uint8_t> bytes(1500);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  // 30 random payloads of the data packet's size, 10 of other sizes, 10 too large for a slot,
  // 10 position packets of the wrong size.
  for (int i = 0; i < 30; ++i) send_udp(data_port, bytes.data() + i, 1206);
  for (int i = 0; i < 10; ++i) send_udp(data_port, bytes.data(), static_cast<std::size_t>(1 + i * 97));
  for (int i = 0; i < 10; ++i) send_udp(data_port, bytes.data(), 1400);
  for (int i = 0; i < 10; ++i) send_udp(position_port, bytes.data(), 100);
  // Odometry: 15 malformed (sizes, magic, a NaN pose), 5 good.
  for (int i = 0; i < 5; ++i) send_udp(odometry_port, bytes.data(), 64);
  for (int i = 0; i < 5; ++i) send_udp(odometry_port, bytes.data(), 63);
  motl::Odometry nan_pose;
  nan_pose.stamp_ns = 1'767'268'800'000'000'000;
  nan_pose.x_m = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    const auto b = motl::odometry::encode(nan_pose, static_cast<std::uint32_t>(i));
    send_udp(odometry_port, b.data(), b.size());
  }
  motl::Odometry good;
  good.stamp_ns = 1'767'268'800'000'000'000;
  for (int i = 0; i < 5; ++i) {
    good.stamp_ns += 20'000'000;
    const auto b = motl::odometry::encode(good, static_cast<std::uint32_t>(100 + i));
    send_udp(odometry_port, b.data(), b.size());
  }

  std::string status;
  ASSERT_TRUE(poll_until(
      [&] {
        status = http_get(status_port, "/status");
        return json_number(status, "received", status.find("\"odometry\":")) == 5 &&
               json_number(status, "total", status.find("\"drops\":")) >= 60;
      },
      std::chrono::seconds(20)))
      << status;
  const std::size_t drops = status.find("\"drops\":");
  EXPECT_EQ(json_number(status, "truncated", drops), 10) << status;
  EXPECT_EQ(json_number(status, "wrong_size", drops), 20) << status;  // 10 data + 10 position
  EXPECT_EQ(json_number(status, "total", drops), 60) << status;       // every datagram sent
  EXPECT_EQ(json_number(status, "data_packets"), 0) << status;
  EXPECT_EQ(json_number(status, "refused", status.find("\"odometry\":")), 15) << status;

  ::kill(motld, SIGTERM);
  const int stopped = wait_for(motld, std::chrono::seconds(30));
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir / "motld.err");
  fs::remove_all(dir);
}

}  // namespace
