// Hostile input at motld's network boundaries, over real sockets: garbage, oversize and
// misdirected datagrams on the VLP-16 ports and malformed odometry. Each must be a counted drop
// in /status, never a crash, and motld must still stop cleanly. A port another motld holds must
// stop the second one.

#include <signal.h>
#include <time.h>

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
  // Well-formed but hostile: a far-future stamp (it used to become the buffer's newest message
  // and leave every later frame without a pose), one far in the past, an absurd pose.
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const std::int64_t now_ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  motl::Odometry hostile;
  for (const std::int64_t stamp : {now_ns + std::int64_t{3'600'000'000'000}, now_ns - std::int64_t{3'600'000'000'000}, now_ns}) {
    hostile.stamp_ns = stamp;
    hostile.x_m = stamp == now_ns ? 1e9 : 0.0;
    const auto b = motl::odometry::encode(hostile, 50);
    send_udp(odometry_port, b.data(), b.size());
  }
  motl::Odometry good;
  good.stamp_ns = now_ns;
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
  const std::size_t odometry = status.find("\"odometry\":");
  EXPECT_EQ(json_number(status, "refused", odometry), 15) << status;
  EXPECT_EQ(json_number(status, "stamp_future", odometry), 1) << status;
  EXPECT_EQ(json_number(status, "stamp_past", odometry), 1) << status;
  EXPECT_EQ(json_number(status, "implausible", odometry), 1) << status;

  ::kill(motld, SIGTERM);
  const int stopped = wait_for(motld, std::chrono::seconds(30));
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir / "motld.err");
  fs::remove_all(dir);
}

// A second motld on the ports of a running one must exit 1 naming the port (README "Exit
// status"), not share the port and leave the first one receiving nothing.
TEST(MotldFaultTest, ASecondMotldOnATakenUdpPortExitsOneNamingIt) {
  const fs::path dir = make_temp_dir("motl-fault");
  ASSERT_FALSE(dir.empty());
  const fs::path ready = dir / "ready";
  const pid_t first = spawn(motld_command(MOTLD_PATH, dir, ready), dir / "first.out", dir / "first.err");
  ASSERT_GT(first, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(20))) << read_text(dir / "first.err");
  auto ports = read_key_values(ready);
  for (const std::string key : {"vlp16_port", "odometry_port"}) {
    const std::string port = ports[key];
    const std::string set = key == "vlp16_port" ? "vlp16.port=" + port : "odometry.port=" + port;
    const fs::path second_dir = dir / key;
    fs::create_directories(second_dir);
    const pid_t second = spawn(motld_command(MOTLD_PATH, second_dir, second_dir / "ready", {set}),
                               second_dir / "out", second_dir / "err");
    ASSERT_GT(second, 0);
    const int status = wait_for(second, std::chrono::seconds(20));
    if (status == -1) {  // it runs: end it
      ::kill(second, SIGKILL);
      wait_for(second, std::chrono::seconds(5));
    }
    const std::string err = read_text(second_dir / "err");
    EXPECT_TRUE(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 1) << key << ": " << err;
    EXPECT_NE(err.find("cannot start"), std::string::npos) << err;
    EXPECT_NE(err.find(":" + port + ": Address already in use"), std::string::npos) << err;
  }
  ::kill(first, SIGTERM);
  const int stopped = wait_for(first, std::chrono::seconds(30));
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir / "first.err");
  fs::remove_all(dir);
}

}  // namespace

namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace

// A pipeline thread that stops iterating withholds systemd's watchdog pings and is named in the
// log; once it iterates again the pings resume. The odometry thread is the one stalled here
// (MOTL_TEST_STALL, README "Tests"): the watchdog used to watch the VLP-16, 3D detection and
// tracker threads only.
TEST(MotldFaultTest, AStalledThreadWithholdsTheWatchdogUntilItIteratesAgain) {
  const fs::path dir = make_temp_dir("motl-stall");
  ASSERT_FALSE(dir.empty());
  const fs::path ready = dir / "ready", trigger = dir / "stall", err = dir / "motld.err";
  NotifySocket notify(dir / "notify");
  const pid_t motld = spawn(motld_command(MOTLD_PATH, dir, ready), dir / "motld.out", err,
                            {"NOTIFY_SOCKET=" + notify.path().string(), "WATCHDOG_USEC=1000000",
                             "MOTL_TEST_STALL=motl-odometry:" + trigger.string()});
  ASSERT_GT(motld, 0);
  auto pings = [&] { return count_of(notify.drain(), "WATCHDOG=1"); };
  ASSERT_TRUE(poll_until([&] { return pings() >= 2; }, std::chrono::seconds(30))) << notify.drain() << read_text(err);

  std::ofstream(trigger) << "stall\n";
  ASSERT_TRUE(poll_until(
      [&] { return read_text(err).find("watchdog: motl-odometry stopped iterating") != std::string::npos; },
      std::chrono::seconds(30)))
      << read_text(err);
  // Withheld for as long as the thread stalls (pings sent before the stall was seen are counted
  // in `withheld_from`: the socket holds them).
  const std::size_t withheld_from = pings();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_EQ(pings(), withheld_from) << notify.drain();
  EXPECT_EQ(read_text(err).find("motl-detect3d stopped"), std::string::npos) << read_text(err);

  fs::remove(trigger);
  EXPECT_TRUE(poll_until([&] { return pings() > withheld_from; }, std::chrono::seconds(30))) << read_text(err);
  EXPECT_TRUE(poll_until(
      [&] { return read_text(err).find("watchdog: motl-odometry iterating again") != std::string::npos; },
      std::chrono::seconds(10)))
      << read_text(err);

  ::kill(motld, SIGTERM);
  const int stopped = wait_for(motld, std::chrono::seconds(30));
  EXPECT_TRUE(stopped != -1 && WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(err);
  fs::remove_all(dir);
}
