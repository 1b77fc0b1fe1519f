// The whole learning loop in motld, as a user runs it: `motl sim` renders 40 s of the atrium,
// motld runs as a real process on free ports with odometry and track output enabled, and
// `motl replay` sends the recording (VLP-16 and odometry) over loopback UDP at real-time pace
// (motld stamps data on the host clock, so a faster replay would make people look faster). motld must track
// people, publish tracks as JSON datagrams, retrain at least once in the background, save what
// it learned, and load it again after a restart.

#include <poll.h>
#include <signal.h>

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace {

using namespace motl::test;

class LearningLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "motl-learning-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    if (motld_ > 0) {
      ::kill(motld_, SIGKILL);
      wait_for(motld_, std::chrono::seconds(5));
    }
    if (output_fd_ >= 0) ::close(output_fd_);
    fs::remove_all(dir_);
  }

  // Starts motld on free ports; returns its ready-file values.
  std::map<std::string, std::string> start_motld(const std::string& name) {
    const fs::path ready = dir_ / (name + ".ready");
    motld_ = spawn({MOTLD_PATH, "--config", std::string(MOTL_SOURCE_DIR) + "/config/motld.yaml",
                    "--set", "vlp16.bind_address=127.0.0.1", "--set", "vlp16.port=0", "--set",
                    "vlp16.position_port=" + std::to_string(free_udp_port()), "--set", "status.port=0", "--set",
                    "odometry.enabled=true", "--set", "odometry.port=0", "--set", "output.address=127.0.0.1",
                    "--set", "output.port=" + std::to_string(output_port_), "--set", "learner.batch_positives=100",
                    "--set", "learner.batch_negatives=100", "--set", "detection.sensor_x_m=0.1", "--set",
                    "detection.sensor_z_m=0.85", "--set", "status.log_interval_s=1", "--set",
                    "state_dir=" + (dir_ / "state").string(), "--ready-file", ready.string()},
                   dir_ / (name + ".out"), dir_ / (name + ".err"));
    EXPECT_GT(motld_, 0);
    EXPECT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(20)))
        << read_text(dir_ / (name + ".err"));
    return read_key_values(ready);
  }

  int stop_motld() {
    ::kill(motld_, SIGTERM);
    const int status = wait_for(motld_, std::chrono::seconds(60));
    motld_ = -1;
    return status;
  }

  void open_output() {
    output_fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(output_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    int big = 8 << 20;
    ::setsockopt(output_fd_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    socklen_t size = sizeof a;
    ::getsockname(output_fd_, reinterpret_cast<sockaddr*>(&a), &size);
    output_port_ = ntohs(a.sin_port);
  }

  // Every output datagram received so far.
  std::vector<std::string> drain_output() {
    std::vector<std::string> out;
    std::vector<char> buffer(70000);
    pollfd p{output_fd_, POLLIN, 0};
    while (::poll(&p, 1, 0) == 1) {
      const ssize_t n = ::recv(output_fd_, buffer.data(), buffer.size(), 0);
      if (n <= 0) break;
      out.emplace_back(buffer.data(), static_cast<std::size_t>(n));
    }
    return out;
  }

  fs::path dir_;
  pid_t motld_ = -1;
  int output_fd_ = -1;
  std::uint16_t output_port_ = 0;
};

TEST_F(LearningLoopTest, TracksPeopleRetrainsInTheBackgroundAndKeepsWhatItLearned) {
  const fs::path recording = dir_ / "atrium";
  const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                           "--seed", "1", "--duration", "40", "--out", recording.string(), "--quiet"},
                          dir_ / "sim.out", dir_ / "sim.err");
  const int sim_status = wait_for(sim, std::chrono::seconds(300));
  ASSERT_TRUE(WIFEXITED(sim_status) && WEXITSTATUS(sim_status) == 0) << read_text(dir_ / "sim.err");

  open_output();
  std::map<std::string, std::string> ports = start_motld("first");
  const std::uint16_t status_port = static_cast<std::uint16_t>(std::stoi(ports["status_port"]));
  const pid_t replay = spawn({MOTL_TOOL_PATH, "replay", recording.string(), "--to", "127.0.0.1:" + ports["vlp16_port"],
                              "--position-port", ports["vlp16_position_port"], "--odom-port", ports["odometry_port"],
                              "--speed", "1", "--quiet"},
                             dir_ / "replay.out", dir_ / "replay.err");
  const int replay_status = wait_for(replay, std::chrono::seconds(300));
  ASSERT_TRUE(WIFEXITED(replay_status) && WEXITSTATUS(replay_status) == 0) << read_text(dir_ / "replay.err");

  // Training runs in the background: wait for the first model to be published.
  std::string status;
  const bool retrained = poll_until(
      [&] {
        status = http_get(status_port, "/status");
        return json_number(status, "model_iteration") >= 1;
      },
      std::chrono::seconds(120));
  ASSERT_TRUE(retrained) << status << read_text(dir_ / "first.err");
  const std::size_t perception = status.find("\"perception\":");
  ASSERT_NE(perception, std::string::npos);
  EXPECT_GT(json_number(status, "tracks_born", perception), 0) << status;
  EXPECT_GT(json_number(status, "human_trajectories", perception), 0) << status;
  EXPECT_GT(json_number(status, "received", status.find("\"odometry\":", perception)), 0) << status;
  EXPECT_EQ(json_number(status, "frames_without_pose", perception), 0) << status;
  // Every revolution was processed or counted as dropped (at most a queue's worth in flight).
  // A loaded machine, or a sanitized build, may drop a few at real time; zero loss is a
  // benchmark figure (`motl bench pipeline`), so here no more than one in twenty.
  const long long received = json_number(status, "revolutions_received", perception);
  const long long processed = json_number(status, "revolutions_processed", perception);
  const long long dropped = json_number(status, "revolutions_dropped", perception);
  EXPECT_GE(received, processed + dropped) << status;
  EXPECT_LE(received, processed + dropped + json_number(status, "queue_capacity", perception)) << status;
  EXPECT_LE(dropped * 20, received) << status;
  EXPECT_LE(json_number(status, "samples_dropped", perception) * 20,
            json_number(status, "samples_received", status.find("\"learner\":", perception)))
      << status;
  EXPECT_GE(json_number(status, "positives_seen", perception), 100) << status;

  // Tracks and detections went out as JSON datagrams; some tracks were live.
  std::size_t tracks = 0, with_tracks = 0, detections = 0;
  for (const std::string& d : drain_output()) {
    if (d.rfind("{\"type\":\"tracks\"", 0) == 0) {
      ++tracks;
      if (d.find("\"id\":") != std::string::npos) ++with_tracks;
      EXPECT_NE(d.find("\"frame\":\"odom\""), std::string::npos) << d;
    } else if (d.rfind("{\"type\":\"detections\"", 0) == 0) {
      ++detections;
    }
  }
  EXPECT_GT(tracks, 100u);
  EXPECT_GT(with_tracks, 10u);
  EXPECT_GT(detections, 100u);

  const int stopped = stop_motld();
  ASSERT_TRUE(WIFEXITED(stopped)) << read_text(dir_ / "first.err");
  EXPECT_EQ(WEXITSTATUS(stopped), 0) << read_text(dir_ / "first.err");
  EXPECT_TRUE(fs::exists(dir_ / "state" / "model.bin"));
  EXPECT_TRUE(fs::exists(dir_ / "state" / "samples.bin"));

  // A restart picks up the model and the samples: nothing learned is lost.
  ports = start_motld("second");
  const std::string again = http_get(static_cast<std::uint16_t>(std::stoi(ports["status_port"])), "/status");
  EXPECT_GE(json_number(again, "model_iteration"), 1) << again;
  EXPECT_GE(json_number(again, "positives_seen", again.find("\"learner\":")), 100) << again;
  const int stopped_again = stop_motld();
  EXPECT_TRUE(WIFEXITED(stopped_again) && WEXITSTATUS(stopped_again) == 0) << read_text(dir_ / "second.err");
}

}  // namespace
