// End to end over real loopback UDP: `motl sim` renders a 20 s atrium recording, motld runs as a
// real process on free ports, `motl replay` sends the recording at 10x, and GET /status must show
// every datagram received, nothing dropped, and the same revolutions an offline decode of the
// same pcap finds. Then SIGTERM must stop motld with exit code 0.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "process_util.hpp"

namespace {

using namespace motl::test;

struct Expected {
  std::uint64_t datagrams = 0, data_packets = 0, position_packets = 0, revolutions = 0, lost_packets = 0;
};

// Decodes the recording offline exactly as motld does, without the final flush: /status is read
// while motld runs, before it flushes the revolution in progress.
Expected decode_offline(const fs::path& pcap) {
  motl::PcapSourceOptions options;
  options.path = pcap.string();
  motl::PcapSource source(options);
  motl::vlp16::Stream stream;
  std::vector<motl::Revolution> completed;
  motl::Datagram d{};
  while (source.read(d, std::chrono::milliseconds(0)) == motl::ReadResult::kDatagram) {
    (void)stream.add(d, completed);
    completed.clear();
  }
  const auto& c = stream.counters();
  return {c.datagrams, c.data_packets, c.position_packets, c.assembler.revolutions, c.assembler.lost_packets};
}

class DaemonReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "motl-e2e-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    if (motld_ > 0 && wait_for(motld_, std::chrono::milliseconds(0)) == -1) {
      ::kill(motld_, SIGKILL);
      wait_for(motld_, std::chrono::seconds(5));
    }
    if (!HasFailure()) fs::remove_all(dir_);
    else std::fprintf(stderr, "kept %s for inspection\n", dir_.c_str());
  }
  // An atrium recording of `seconds` from `seed`, made by `motl sim` into dir_/atrium.
  fs::path simulate(int seed, int seconds) {
    const fs::path recording = dir_ / "atrium";
    const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                             "--seed", std::to_string(seed), "--duration", std::to_string(seconds), "--out",
                             recording.string()},
                            dir_ / "sim.out", dir_ / "sim.err");
    EXPECT_GT(sim, 0);
    const int status = wait_for(sim, std::chrono::seconds(240));
    EXPECT_TRUE(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "motl sim failed: " << read_text(dir_ / "sim.err");
    return recording;
  }
  fs::path dir_;
  pid_t motld_ = -1;
};

TEST_F(DaemonReplayTest, ReceivesEveryDatagramOfASimulatedRecordingAndStopsCleanly) {
  // 1. A 20 s recording of the atrium scene.
  const fs::path recording = simulate(7, 20);
  ASSERT_FALSE(HasFailure());
  const Expected expected = decode_offline(recording / "vlp16.pcap");
  ASSERT_GT(expected.data_packets, 10000u);  // 20 s at ~754 packets/s
  ASSERT_GT(expected.position_packets, 0u);
  ASSERT_GE(expected.revolutions, 150u);

  // 2. motld on an ephemeral data port, a free position port and an ephemeral status port.
  const std::uint16_t position_port = free_udp_port();
  const fs::path ready = dir_ / "motld.ready";
  NotifySocket notify(dir_ / "notify");
  motld_ = spawn({MOTLD_PATH, "--config", std::string(MOTL_SOURCE_DIR) + "/config/motld.yaml", "--set",
                  "vlp16.bind_address=127.0.0.1", "--set", "vlp16.port=0", "--set",
                  "vlp16.position_port=" + std::to_string(position_port), "--set", "status.port=0", "--set",
                  "status.log_interval_s=1", "--set", "state_dir=" + (dir_ / "state").string(), "--ready-file",
                  ready.string()},
                 dir_ / "motld.out", dir_ / "motld.err",
                 {"NOTIFY_SOCKET=" + notify.path().string(), "WATCHDOG_USEC=1000000"});
  ASSERT_GT(motld_, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready) || wait_for(motld_, std::chrono::milliseconds(0)) != -1; },
                         std::chrono::seconds(10)) && fs::exists(ready))
      << "motld did not become ready: " << read_text(dir_ / "motld.err");
  const auto ports = read_key_values(ready);
  const auto status_port = static_cast<std::uint16_t>(std::stoi(ports.at("status_port")));
  const std::string data_port = ports.at("vlp16_port");
  EXPECT_EQ(ports.at("vlp16_position_port"), std::to_string(position_port));
  EXPECT_TRUE(poll_until([&] { return notify.drain().find("READY=1") != std::string::npos; }, std::chrono::seconds(5)))
      << notify.drain();
  EXPECT_NE(read_text(dir_ / "motld.err").find("status listening on 127.0.0.1:" + std::to_string(status_port)),
            std::string::npos);

  // 3. Replay at 10x.
  const pid_t replay = spawn({MOTL_TOOL_PATH, "replay", recording.string(), "--to", "127.0.0.1:" + data_port,
                              "--position-port", std::to_string(position_port), "--speed", "10", "--quiet"},
                             dir_ / "replay.out", dir_ / "replay.err");
  ASSERT_GT(replay, 0);
  const int replay_status = wait_for(replay, std::chrono::seconds(60));
  ASSERT_TRUE(replay_status != -1 && WIFEXITED(replay_status) && WEXITSTATUS(replay_status) == 0)
      << read_text(dir_ / "replay.err");
  const std::string replay_out = read_text(dir_ / "replay.out");
  EXPECT_NE(replay_out.find("sent " + std::to_string(expected.datagrams) + " datagrams (data " +
                            std::to_string(expected.data_packets) + ", position " +
                            std::to_string(expected.position_packets) + ", other 0, odometry 0)"),
            std::string::npos)
      << replay_out;

  // 4. Accounting: every datagram sent is received or counted by the kernel, and every one
  // received is decoded or counted as a drop. Then, on a quiet machine, nothing is dropped and
  // motld decodes exactly what an offline decode finds. On a loaded one the receiver's queue may
  // overflow at 10x (queue_full, counted): zero loss at 10x is a benchmark figure, not something
  // a test on a shared machine can promise.
  std::string status;
  auto accounted = [&](std::uint64_t sent) {
    return poll_until(
        [&] {
          status = http_get(status_port, "/status");
          const long long received = json_number(status, "datagrams");
          return received + json_number(status, "kernel_drops") == static_cast<long long>(sent) &&
                 json_number(status, "processed") + json_number(status, "queue_full") == received;
        },
        std::chrono::seconds(30));
  };
  EXPECT_TRUE(accounted(expected.datagrams)) << status;
  const std::size_t drops = status.find("\"drops\":");
  ASSERT_NE(drops, std::string::npos);
  const long long queue_full = json_number(status, "queue_full", drops);
  const bool lossless = queue_full == 0 && json_number(status, "kernel_drops") == 0;
  EXPECT_EQ(json_number(status, "data_packets") + json_number(status, "position_packets") +
                json_number(status, "total", drops) - queue_full,
            json_number(status, "processed"))
      << status;
  for (const char* reason : {"truncated", "malformed", "filtered", "other_port", "wrong_size", "bad_block_flag",
                             "bad_azimuth", "bad_timestamp", "bad_return_mode", "unsupported_product", "bad_position",
                             "off_timeline"}) {
    EXPECT_EQ(json_number(status, reason, drops), 0) << reason << " in " << status;
  }
  EXPECT_EQ(json_number(status, "reordered"), 0);
  if (lossless) {
    EXPECT_EQ(json_number(status, "data_packets"), static_cast<long long>(expected.data_packets));
    EXPECT_EQ(json_number(status, "position_packets"), static_cast<long long>(expected.position_packets));
    EXPECT_EQ(json_number(status, "revolutions"), static_cast<long long>(expected.revolutions));
    EXPECT_EQ(json_number(status, "lost_packets"), static_cast<long long>(expected.lost_packets));
  } else {
    std::printf("daemon_replay_test: a loaded machine: %lld datagrams dropped at a full queue, %lld by the kernel\n",
                queue_full, json_number(status, "kernel_drops"));
    // A loss costs at most the revolutions it covers (75 data packets a turn).
    const long long lost = queue_full + json_number(status, "kernel_drops");
    EXPECT_GE(json_number(status, "revolutions"), static_cast<long long>(expected.revolutions) - lost / 75 - 2) << status;
  }
  EXPECT_NE(status.find("\"product\":\"VLP-16\""), std::string::npos) << status;

  // The periodic STATUS= for systemctl status, with the packet rate.
  EXPECT_TRUE(poll_until([&] { return notify.drain().find("STATUS=vlp16: ") != std::string::npos; },
                         std::chrono::seconds(5)))
      << notify.drain();

  // 5. The same recording again into the running motld: its sensor clock steps back 20 s. motld
  // adopts the new timeline (one clock reset) and assembles the second pass as the first; before,
  // every packet of it was dropped as reordered.
  const pid_t again = spawn({MOTL_TOOL_PATH, "replay", recording.string(), "--to", "127.0.0.1:" + data_port,
                             "--position-port", std::to_string(position_port), "--speed", "10", "--quiet"},
                            dir_ / "replay2.out", dir_ / "replay2.err");
  ASSERT_GT(again, 0);
  const int again_status = wait_for(again, std::chrono::seconds(60));
  ASSERT_TRUE(again_status != -1 && WIFEXITED(again_status) && WEXITSTATUS(again_status) == 0)
      << read_text(dir_ / "replay2.err");
  EXPECT_TRUE(accounted(2 * expected.datagrams)) << status;
  EXPECT_EQ(json_number(status, "clock_resets"), 1) << status;
  EXPECT_EQ(json_number(status, "reordered"), 0) << status;
  const long long queue_full_2 = json_number(status, "queue_full", status.find("\"drops\":"));
  if (queue_full_2 == 0 && json_number(status, "kernel_drops") == 0) {
    // Every data packet decoded, or dropped while the new timeline was confirmed.
    EXPECT_EQ(json_number(status, "data_packets") + json_number(status, "off_timeline", status.find("\"drops\":")),
              static_cast<long long>(2 * expected.data_packets))
        << status;
    // The second pass lost only the packets that confirmed the new timeline (< 1 revolution) and
    // the first pass's last partial revolution.
    EXPECT_GE(json_number(status, "revolutions"), static_cast<long long>(2 * expected.revolutions - 2)) << status;
  } else {
    const long long lost = queue_full_2 + json_number(status, "kernel_drops");
    EXPECT_GE(json_number(status, "revolutions"), static_cast<long long>(2 * expected.revolutions) - lost / 75 - 3)
        << status;
  }
  EXPECT_NE(read_text(dir_ / "motld.err").find("sensor clock stepped back"), std::string::npos);

  // 6. The sensor falls silent: health turns "degraded" (not a fault, and the watchdog is still
  // fed), logged once.
  // (The notification socket is drained meanwhile: a datagram socket queues only a few messages.)
  EXPECT_TRUE(poll_until(
      [&] {
        status = http_get(status_port, "/status");
        return status.find("\"health\":{\"state\":\"degraded\"") != std::string::npos &&
               notify.drain().find("STATUS=degraded: vlp16: no data") != std::string::npos;
      },
      std::chrono::seconds(20)))
      << status << notify.drain();
  EXPECT_NE(status.find("vlp16: no data"), std::string::npos) << status;

  // 7. SIGTERM: a clean stop with a final summary and exit code 0.
  ASSERT_EQ(::kill(motld_, SIGTERM), 0);
  const int motld_status = wait_for(motld_, std::chrono::seconds(10));
  motld_ = -1;
  const std::string log = read_text(dir_ / "motld.err");
  ASSERT_NE(motld_status, -1) << "motld did not stop within 10 s";
  EXPECT_TRUE(WIFEXITED(motld_status) && WEXITSTATUS(motld_status) == 0) << log;
  EXPECT_NE(log.find("summary after"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(ready));
  const std::string notified = notify.drain();
  EXPECT_NE(notified.find("WATCHDOG=1"), std::string::npos) << notified;
  EXPECT_NE(notified.find("STATUS=degraded: vlp16: no data"), std::string::npos) << notified;
  // Logged once per change of the report: never the same health line twice in a row (a loaded
  // machine may add a real change in between, e.g. a moment of "fault" while detection lags).
  std::vector<std::string> health_lines;
  for (std::size_t at = log.find("health: "); at != std::string::npos; at = log.find("health: ", at + 1))
    health_lines.push_back(log.substr(at, log.find('\n', at) - at));
  EXPECT_NE(std::find(health_lines.begin(), health_lines.end(),
                      "health: degraded: vlp16: no data in the last 5 s (sensor absent, silent or on another port)"),
            health_lines.end())
      << log;
  for (std::size_t i = 1; i < health_lines.size(); ++i) EXPECT_NE(health_lines[i], health_lines[i - 1]) << log;
  EXPECT_NE(notified.find("STOPPING=1"), std::string::npos) << notified;
  EXPECT_LT(notified.find("READY=1"), notified.find("STOPPING=1")) << notified;
}

// A recording replayed again into a running motld at 10x, with its odometry and its Hokuyo. The first pass's
// data ran ahead of the host clock (a 30 s recording in 3 s: 27 s of lead, so that the second
// pass starts more than 1 s behind however long the machine takes between them); the second pass's
// VLP-16 clock steps back and motld maps it to the host clock again, as `motl replay` stamps the
// second pass's odometry. Before, the 3D frames of the second pass were older than the tracker's
// time and its odometry older than the old pass's data clock: 4,829 of 6,000 odometry messages
// refused as stamp_past and 133 of 1,199 frames tracked (a 120 s recording). Now the tracker and
// the 3D stage start a new timeline (counted, logged) and the second pass is tracked like the first.
// The Hokuyo reconnects to the second replay, maybe before the VLP-16's new timeline is seen, and
// must join that timeline, not stay ahead of it with the old pass's lead.
TEST_F(DaemonReplayTest, ARecordingReplayedAgainFasterThanRealTimeIsTrackedWithItsOdometryAndHokuyo) {
  const fs::path recording = simulate(8, 30);
  ASSERT_FALSE(HasFailure());
  ASSERT_TRUE(fs::exists(recording / "hokuyo.scip"));
  const std::uint16_t position_port = free_udp_port(), odometry_port = free_udp_port(), hokuyo_port = free_udp_port();
  const std::string hokuyo = "tcp:127.0.0.1:" + std::to_string(hokuyo_port);
  const fs::path ready = dir_ / "motld.ready";
  motld_ = spawn({MOTLD_PATH, "--config", std::string(MOTL_SOURCE_DIR) + "/config/motld.yaml", "--set",
                  "vlp16.bind_address=127.0.0.1", "--set", "vlp16.port=0", "--set",
                  "vlp16.position_port=" + std::to_string(position_port), "--set", "status.port=0", "--set",
                  "odometry.enabled=true", "--set", "odometry.bind_address=127.0.0.1", "--set",
                  "odometry.port=" + std::to_string(odometry_port), "--set", "hokuyo.enabled=true", "--set",
                  "hokuyo.address=" + hokuyo, "--set", "hokuyo.reconnect_min_s=0.1", "--set",
                  "hokuyo.reconnect_max_s=0.5", "--set", "labels.mode=3d+2d", "--set",
                  "state_dir=" + (dir_ / "state").string(), "--ready-file", ready.string()},
                 dir_ / "motld.out", dir_ / "motld.err");
  ASSERT_GT(motld_, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready) || wait_for(motld_, std::chrono::milliseconds(0)) != -1; },
                         std::chrono::seconds(10)) && fs::exists(ready))
      << read_text(dir_ / "motld.err");
  const auto ports = read_key_values(ready);
  const auto status_port = static_cast<std::uint16_t>(std::stoi(ports.at("status_port")));

  struct Pass {
    long long revolutions = 0, tracked = 0, odometry = 0, past = 0, without_pose = 0, restarts = 0;
    long long lidar = 0, legs = 0, late = 0;  // frames into the merger, and those refused as late
    long long served = 0;                     // Hokuyo scans the replay sent
    long long lost = 0;                       // VLP-16 datagrams dropped: full queue, kernel
    long long datagrams = 0;                  // VLP-16 datagrams the replay sent
  };
  auto replay_and_read = [&](const char* name) {
    const pid_t replay = spawn({MOTL_TOOL_PATH, "replay", recording.string(), "--to", "127.0.0.1:" + ports.at("vlp16_port"),
                                "--position-port", std::to_string(position_port), "--odom-port",
                                std::to_string(odometry_port), "--hokuyo", hokuyo, "--speed", "10", "--quiet"},
                               dir_ / (std::string(name) + ".out"), dir_ / (std::string(name) + ".err"));
    EXPECT_GT(replay, 0);
    const int st = wait_for(replay, std::chrono::seconds(120));
    EXPECT_TRUE(st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0) << read_text(dir_ / (std::string(name) + ".err"));
    // Drained: every revolution received has been through detection and its frame through the
    // tracker (the frame counts stay put over two reads).
    std::string status;
    long long frames = -1;
    poll_until(
        [&] {
          std::this_thread::sleep_for(std::chrono::milliseconds(300));
          status = http_get(status_port, "/status");
          const std::size_t d = status.find("\"detection\":");
          const long long received = json_number(status, "revolutions_received", d);
          const long long before = frames;
          frames = json_number(status, "frames", status.find("\"tracking\":"));
          return received > 0 && frames == before &&
                 received == json_number(status, "revolutions_processed", d) + json_number(status, "revolutions_dropped", d);
        },
        std::chrono::seconds(30));
    const std::size_t p = status.find("\"perception\":");
    const std::size_t odometry = status.find("\"odometry\":", p);
    Pass pass;
    // The frames that reached the tracker: a loaded machine may drop some at a full frame queue.
    pass.revolutions = json_number(status, "revolutions_processed", p) - json_number(status, "frames_dropped", p);
    pass.tracked = json_number(status, "frames", status.find("\"tracking\":", p));
    pass.odometry = json_number(status, "received", odometry);
    pass.past = json_number(status, "stamp_past", odometry);
    pass.without_pose = json_number(status, "frames_without_pose", odometry);
    pass.restarts = json_number(status, "timeline_restarts", p);
    pass.lost = json_number(status, "queue_full", status.find("\"drops\":")) + json_number(status, "kernel_drops");
    const std::size_t merge = status.find("\"merge\":", p);
    pass.lidar = json_number(status, "lidar3d", status.find("\"added\":", merge));
    pass.legs = json_number(status, "legs2d", status.find("\"added\":", merge));
    pass.late = json_number(status, "lidar3d", status.find("\"late\":", merge)) +
                json_number(status, "legs2d", status.find("\"late\":", merge));
    // "served N recorded Hokuyo scans (M scan replies sent)": M reached motld (it connects a
    // little after the replay starts, more or less soon).
    const std::string out = read_text(dir_ / (std::string(name) + ".out"));
    const std::size_t at = out.find(" scan replies sent");
    const std::size_t open = out.rfind('(', at);
    if (at != std::string::npos && open != std::string::npos) pass.served = std::atoll(out.c_str() + open + 1);
    const std::size_t sent_at = out.find("sent ");  // "sent N datagrams (data ..."
    if (sent_at != std::string::npos) pass.datagrams = std::atoll(out.c_str() + sent_at + 5);
    return pass;
  };
  const Pass first = replay_and_read("replay1");
  const Pass both = replay_and_read("replay2");
  const std::string log = read_text(dir_ / "motld.err");
  // One new timeline, in the second pass, whatever the load.
  EXPECT_EQ(first.restarts, 0) << log;
  EXPECT_EQ(both.restarts, 1) << log;
  EXPECT_NE(log.find("tracking: the data timeline started again"), std::string::npos) << log;
  // What the second pass gives needs a receiver that kept up at 10x: a sanitized build or a
  // loaded machine drops most datagrams at a full queue (counted), and then the data clock the
  // odometry is checked against lags behind the replay in both passes alike.
  if (both.lost * 100 > first.datagrams + both.datagrams) {
    std::printf("daemon_replay_test: a loaded machine: %lld VLP-16 datagrams dropped at 10x; the passes' counts "
                "are not compared\n",
                both.lost);
  } else {
    const long long sent = 30 * 50;  // odometry: 50 Hz for 30 s, each pass
    EXPECT_GE(first.odometry, sent * 9 / 10) << log;
    EXPECT_GE(first.tracked, first.revolutions * 9 / 10);
    // The second pass: its odometry taken (a few messages may come before its first revolution
    // moves the data clock back), its frames tracked with a pose.
    EXPECT_GE(both.odometry - first.odometry, sent * 9 / 10) << "stamp_past " << both.past << "\n" << log;
    EXPECT_GE(both.tracked - first.tracked, (both.revolutions - first.revolutions) * 9 / 10)
        << both.tracked << " frames tracked of " << both.revolutions << " revolutions\n" << log;
    EXPECT_LE(both.without_pose - first.without_pose, (both.revolutions - first.revolutions) / 10) << log;
    // The Hokuyo's scans of both passes went through the merger in order with the 3D frames.
    EXPECT_GT(first.served, 500);
    EXPECT_GE(first.legs, first.served * 9 / 10) << log;
    EXPECT_GE(both.legs - first.legs, both.served * 9 / 10) << log;
    EXPECT_LE(both.late - first.late, (both.lidar - first.lidar + both.legs - first.legs) / 20)
        << "late " << both.late << "\n" << log;
  }
  ASSERT_EQ(::kill(motld_, SIGTERM), 0);
  const int stopped = wait_for(motld_, std::chrono::seconds(20));
  motld_ = -1;
  EXPECT_TRUE(stopped != -1 && WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << log;
}

}  // namespace
