// Soak: motld fed live by `motl sim` (VLP-16 and odometry at real-time pace) for SOAK_SECONDS
// (default 30) while hostile datagrams arrive on its ports. Throughout, nothing may be dropped
// for lack of capacity, hostile input must be counted, and motld's memory must level off; at the
// end it must stop cleanly. Run longer with SOAK_SECONDS=3600 ctest -L soak.

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace {

using namespace motl::test;

long resident_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

void send_garbage(std::uint16_t port, std::mt19937& rng) {
  std::vector<std::uint8_t> bytes(1 + rng() % 1500);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  send_udp(port, bytes.data(), bytes.size());
}

TEST(SoakTest, RunsLiveForAWhileWithoutLossLeaksOrCrashes) {
  const char* env = std::getenv("SOAK_SECONDS");
  const int seconds = env != nullptr ? std::max(10, std::atoi(env)) : 30;
  const fs::path dir = make_temp_dir("motl-soak");
  ASSERT_FALSE(dir.empty());
  const fs::path ready = dir / "ready";
  const pid_t motld = spawn(motld_command(MOTLD_PATH, dir, ready,
                                          {"detection.sensor_x_m=0.1", "detection.sensor_z_m=0.85",
                                           "learner.batch_positives=100", "learner.batch_negatives=100"}),
                            dir / "motld.out", dir / "motld.err");
  ASSERT_GT(motld, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(20))) << read_text(dir / "motld.err");
  auto ports = read_key_values(ready);
  const auto status_port = static_cast<std::uint16_t>(std::stoi(ports["status_port"]));
  const auto data_port = static_cast<std::uint16_t>(std::stoi(ports["vlp16_port"]));
  const auto odometry_port = static_cast<std::uint16_t>(std::stoi(ports["odometry_port"]));
  const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                           "--seed", "5", "--duration", std::to_string(seconds), "--live",
                           "127.0.0.1:" + ports["vlp16_port"], "--position-port", ports["vlp16_position_port"],
                           "--odom-port", ports["odometry_port"], "--quiet"},
                          dir / "sim.out", dir / "sim.err");
  ASSERT_GT(sim, 0);

  std::mt19937 rng(11);
  std::vector<long> rss;
  int garbage = 0;
  const auto started = Clock::now();
  int status = -1;
  while ((status = wait_for(sim, std::chrono::milliseconds(500))) == -1) {
    for (int i = 0; i < 5; ++i, ++garbage) send_garbage(i % 2 == 0 ? data_port : odometry_port, rng);
    rss.push_back(resident_kib(motld));
    ASSERT_LT(Clock::now() - started, std::chrono::seconds(seconds + 120)) << "the simulator did not finish";
  }
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir / "sim.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the last datagrams land
  const std::string s = http_get(status_port, "/status");
  const std::size_t perception = s.find("\"perception\":");
  EXPECT_EQ(json_number(s, "kernel_drops"), 0) << s;
  EXPECT_EQ(json_number(s, "queue_full"), 0) << s;
  EXPECT_EQ(json_number(s, "revolutions_dropped", perception), 0) << s;
  EXPECT_EQ(json_number(s, "frames_dropped", perception), 0) << s;
  EXPECT_EQ(json_number(s, "samples_dropped", perception), 0) << s;
  EXPECT_GE(json_number(s, "revolutions"), 9 * (seconds - 2)) << s;  // 10 Hz
  // Every garbage datagram was refused: none became a packet, each is counted somewhere.
  const std::size_t odometry = s.find("\"odometry\":", perception);
  const long long refused = json_number(s, "total", s.find("\"drops\":")) + json_number(s, "refused", odometry) +
                            json_number(s, "truncated", odometry);
  EXPECT_EQ(refused, garbage) << s;
  // Memory levels off: the last third grows by less than 25 % over the first third's peak.
  ASSERT_GE(rss.size(), 6u);
  const long early = *std::max_element(rss.begin(), rss.begin() + static_cast<std::ptrdiff_t>(rss.size() / 3));
  const long late = *std::max_element(rss.end() - static_cast<std::ptrdiff_t>(rss.size() / 3), rss.end());
  EXPECT_LT(late, early + early / 4) << "RSS early " << early << " KiB, late " << late << " KiB";
  std::printf("soak: %d s, %d hostile datagrams refused, RSS early %ld KiB, late %ld KiB\n", seconds, garbage, early,
              late);

  ::kill(motld, SIGTERM);
  const int stopped = wait_for(motld, std::chrono::seconds(60));
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir / "motld.err");
  fs::remove_all(dir);
}

}  // namespace
