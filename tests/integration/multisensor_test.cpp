// motld with both LiDARs, end to end: one simulated recording's VLP-16 and odometry datagrams
// over real UDP and its Hokuyo scans over a real pseudo-terminal (motl replay --hokuyo pty:),
// motld reading the "serial" device as it would /dev/ttyACM0. It must learn in the 3d+2d mode,
// publish tracks that both sensors fed, and give the tracker the recorded speeds when the same
// recording is replayed ten times faster (README "Time").

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <map>
#include <set>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process_util.hpp"

namespace {

using namespace motl::test;
using nlohmann::json;

// A UDP socket on an ephemeral loopback port collecting motld's output datagrams.
class OutputSink {
 public:
  OutputSink() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    int size = 8 * 1024 * 1024;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~OutputSink() {
    ::close(fd_);
    if (log_) std::fclose(log_);
  }
  // Every datagram also goes to `path`, one per line, for inspection.
  void log_to(const fs::path& path) { log_ = std::fopen(path.c_str(), "w"); }
  std::uint16_t port() const { return port_; }
  // Reads what is waiting; the documents are kept.
  void drain() {
    std::vector<char> buffer(65536);
    for (ssize_t n; (n = ::recv(fd_, buffer.data(), buffer.size(), 0)) > 0;) {
      json doc = json::parse(buffer.data(), buffer.data() + n, nullptr, false);
      ASSERT_FALSE(doc.is_discarded()) << std::string(buffer.data(), static_cast<std::size_t>(n));
      if (log_) std::fprintf(log_, "%.*s\n", static_cast<int>(n), buffer.data());
      if (doc["type"] == "tracks") tracks_.push_back(std::move(doc));
      else detections_.push_back(std::move(doc));
    }
  }
  const std::vector<json>& tracks() const { return tracks_; }
  const std::vector<json>& detections() const { return detections_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::FILE* log_ = nullptr;
  std::vector<json> tracks_;
  std::vector<json> detections_;
};

struct ReplayRun {
  std::vector<json> tracks;      // output documents
  std::vector<json> detections;
  json status;                // GET /status at the end of the replay
  std::string replay_out;
};

class MultisensorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = make_temp_dir("motl-multisensor");
    ASSERT_FALSE(dir_.empty());
    // 30 s of the atrium, both LiDARs and odometry.
    const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                             "--seed", "31", "--duration", "30", "--out", (dir_ / "rec").string(), "--quiet"},
                            dir_ / "sim.out", dir_ / "sim.err");
    const int status = wait_for(sim, std::chrono::seconds(300));
    ASSERT_TRUE(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir_ / "sim.err");
    ASSERT_TRUE(fs::exists(dir_ / "rec" / "hokuyo.scip"));
  }
  // The work directory (recordings, logs, every output datagram in NAME/output.jsonl) is kept
  // when a test failed, or always with MOTL_KEEP set in the environment.
  static void TearDownTestSuite() {
    if (!failed_ && !std::getenv("MOTL_KEEP")) fs::remove_all(dir_);
    else std::fprintf(stderr, "kept %s for inspection\n", dir_.c_str());
  }
  void TearDown() override { failed_ = failed_ || HasFailure(); }

  // motld on ephemeral ports with the Hokuyo at `hokuyo_address`, the replay at `speed` serving
  // the scans at `serve_address`; returns what motld published and its status at the end.
  ReplayRun replay(const std::string& name, double speed, const std::string& serve_address,
                   const std::string& hokuyo_address, const std::vector<std::string>& extra_sets = {},
                   const std::vector<std::string>& extra_replay_args = {}, const std::string& recording = "rec") {
    ReplayRun run;
    const fs::path work = dir_ / name;
    fs::create_directories(work);
    OutputSink sink;
    sink.log_to(work / "output.jsonl");
    const fs::path ready = work / "motld.ready";
    std::vector<std::string> sets = {"hokuyo.enabled=true", "hokuyo.address=" + hokuyo_address,
                                     "hokuyo.reconnect_min_s=0.1", "hokuyo.reconnect_max_s=0.5", "labels.mode=3d+2d",
                                     "learner.batch_positives=40", "learner.batch_negatives=40",
                                     "output.address=127.0.0.1", "output.port=" + std::to_string(sink.port()),
                                     "status.log_interval_s=1"};
    sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
    const pid_t motld = spawn(motld_command(MOTLD_PATH, work, ready, sets), work / "motld.out", work / "motld.err");
    EXPECT_GT(motld, 0);
    EXPECT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(10)))
        << read_text(work / "motld.err");
    const auto ports = read_key_values(ready);
    const auto status_port = static_cast<std::uint16_t>(std::stoi(ports.at("status_port")));
    std::vector<std::string> replay_command = {
        MOTL_TOOL_PATH, "replay", (dir_ / recording).string(), "--to", "127.0.0.1:" + ports.at("vlp16_port"),
        "--position-port", ports.at("vlp16_position_port"), "--odom-port", ports.at("odometry_port"),
        "--hokuyo", serve_address, "--speed", std::to_string(speed), "--quiet"};
    replay_command.insert(replay_command.end(), extra_replay_args.begin(), extra_replay_args.end());
    const pid_t replay = spawn(replay_command, work / "replay.out", work / "replay.err");
    EXPECT_GT(replay, 0);
    // Output is drained while the replay runs (the socket buffer would overflow otherwise).
    int replay_status = -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(180);
    while ((replay_status = wait_for(replay, std::chrono::milliseconds(50))) == -1 &&
           std::chrono::steady_clock::now() < deadline) {
      sink.drain();
    }
    EXPECT_TRUE(replay_status != -1 && WIFEXITED(replay_status) && WEXITSTATUS(replay_status) == 0)
        << read_text(work / "replay.err");
    // Until the 3D detection thread has every revolution (processed or dropped), then the last
    // frames through the tracker: a busy machine takes longer, not a different path.
    // This is also the test's check that every revolution is accounted for.
    const auto drained = [](const json& st) {
      try {
        const json& d = st.at("perception").at("detection");
        return d.at("revolutions_received").get<std::uint64_t>() ==
               d.at("revolutions_processed").get<std::uint64_t>() + d.at("revolutions_dropped").get<std::uint64_t>();
      } catch (const json::exception&) {
        return false;  // not (yet) a status document
      }
    };
    EXPECT_TRUE(poll_until(
        [&] {
          sink.drain();
          return drained(json::parse(http_get(status_port, "/status"), nullptr, false));
        },
        std::chrono::seconds(60)));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    sink.drain();
    run.status = json::parse(http_get(status_port, "/status"), nullptr, false);
    ::kill(motld, SIGTERM);
    const int motld_status = wait_for(motld, std::chrono::seconds(20));
    EXPECT_TRUE(motld_status != -1 && WIFEXITED(motld_status) && WEXITSTATUS(motld_status) == 0)
        << read_text(work / "motld.err");
    run.tracks = sink.tracks();
    run.detections = sink.detections();
    run.replay_out = read_text(work / "replay.out");
    return run;
  }

  static fs::path dir_;
  static bool failed_;
};

fs::path MultisensorTest::dir_;
bool MultisensorTest::failed_ = false;

TEST_F(MultisensorTest, LearnsFromTheLegDetectorAndPublishesTracksBothSensorsFed) {
  const std::string tty = (dir_ / "ttyACM0").string();
  const ReplayRun run = replay("pty", 2.0, "pty:" + tty, "serial:" + tty);
  ASSERT_FALSE(run.status.is_discarded());
  const json& p = run.status["perception"];
  // The Hokuyo streamed over the pty and every scan went through the leg detector.
  const std::uint64_t served = static_cast<std::uint64_t>(std::atoll(
      run.replay_out.substr(run.replay_out.find("served ") + 7).c_str()));
  EXPECT_GT(served, 1000u) << run.replay_out;
  EXPECT_GE(p["hokuyo"]["connects"].get<int>(), 1) << p["hokuyo"].dump();
  EXPECT_GT(p["hokuyo"]["scans"].get<std::uint64_t>(), 900u) << p["hokuyo"].dump();
  EXPECT_EQ(p["hokuyo"]["clock_resets"].get<int>(), 0) << p["hokuyo"].dump();
  EXPECT_TRUE(p["legs"]["enabled"].get<bool>());
  EXPECT_EQ(p["legs"]["scans"].get<std::uint64_t>() + p["hokuyo"]["queue_drops"].get<std::uint64_t>(),
            p["hokuyo"]["scans"].get<std::uint64_t>());
  EXPECT_GT(p["legs"]["detections"].get<std::uint64_t>(), 500u) << p["legs"].dump();
  // Both detectors' frames were merged into the tracker, nearly none too late.
  const json& merge = p["merge"];
  EXPECT_GT(merge["added"]["legs2d"].get<std::uint64_t>(), 900u) << merge.dump();
  EXPECT_GT(merge["added"]["lidar3d"].get<std::uint64_t>(), 250u) << merge.dump();
  EXPECT_LT(merge["late"]["legs2d"].get<std::uint64_t>() + merge["late"]["lidar3d"].get<std::uint64_t>(),
            merge["added"]["legs2d"].get<std::uint64_t>() / 20)
      << merge.dump();
  EXPECT_EQ(p["tracking"]["out_of_order_frames"].get<int>(), 0) << p["tracking"].dump();
  EXPECT_LT(p["odometry"]["frames_without_pose"].get<std::uint64_t>(), 50u) << p["odometry"].dump();
  // The static map had the robot's pose for most revolutions and found static structure.
  EXPECT_GT(p["detection"]["revolutions_with_pose"].get<std::uint64_t>(), 200u) << p["detection"].dump();
  EXPECT_GT(p["detection"]["static_points"].get<std::uint64_t>(), 0u) << p["detection"].dump();
  // It learned in 3d+2d: trajectories the leg detector confirmed gave positives, a model came out.
  EXPECT_GE(p["learner"]["iteration"].get<int>(), 1) << p["learner"].dump();
  // (Batches of 40: positives are only the frames whose cluster reached adult height, and the
  // model must be back before the replay ends; after it, P >= 0.7 decides and fewer come.)
  EXPECT_GE(p["learner"]["positives_seen"].get<int>(), 40) << p["learner"].dump();
  // Fused tracks: some track took in detections of both sensors.
  std::size_t fused = 0, legs_only = 0;
  for (const json& doc : run.tracks) {
    for (const json& t : doc["tracks"]) {
      const bool lidar = t["seen_by"].contains("lidar3d"), legs = t["seen_by"].contains("legs2d");
      fused += lidar && legs;
      legs_only += legs && !lidar;
    }
  }
  EXPECT_GT(fused, 100u) << "legs-only track states: " << legs_only;
}

// All three sensors from one recording: the VLP-16 and odometry over UDP, the Hokuyo over a pty,
// the Xtion through the real libOpenNI2 and MOTL's driver plugin (the recorded xtion.oni served
// on the plugin's socket). motld learns in the "all" mode and publishes tracks the camera fed;
// the camera is unplugged for 2 s meanwhile and comes back.
TEST_F(MultisensorTest, LearnsFromAllThreeSensorsWhileTheCameraComesAndGoes) {
  const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                           "--seed", "37", "--duration", "30", "--xtion", "--out", (dir_ / "rec-xtion").string(),
                           "--quiet"},
                          dir_ / "sim-xtion.out", dir_ / "sim-xtion.err");
  const int sim_status = wait_for(sim, std::chrono::seconds(300));
  ASSERT_TRUE(sim_status != -1 && WIFEXITED(sim_status) && WEXITSTATUS(sim_status) == 0)
      << read_text(dir_ / "sim-xtion.err");
  ASSERT_TRUE(fs::exists(dir_ / "rec-xtion" / "xtion.oni"));
  const std::string tty = (dir_ / "ttyACM1").string();
  const std::string socket = (dir_ / "xtion.sock").string();
  const ReplayRun run = replay("all", 1.0, "pty:" + tty, "serial:" + tty,
                               {"labels.mode=all", "output.detections=true", "xtion.enabled=true",
                                "xtion.uri=motl-sim://xtion" + socket,
                                "xtion.reconnect_min_s=0.1", "xtion.reconnect_max_s=0.5", "xtion.frame_timeout_s=0.5",
                                "learner.batch_positives=20", "learner.batch_negatives=20"},
                               {"--xtion-socket", socket, "--xtion-fault", "unplug=300"}, "rec-xtion");
  ASSERT_FALSE(run.status.is_discarded());
  // Every datagram motld sent (the tracks and every detector's frames) is valid under the
  // documented schema, checked by Debian's python3-jsonschema.
  {
    const fs::path log = dir_ / "all" / "output.jsonl";
    EXPECT_EQ(run_logged({"/usr/bin/python3", std::string(MOTL_SOURCE_DIR) + "/tests/integration/validate_json_lines.py",
                          std::string(MOTL_SOURCE_DIR) + "/config/schema/motld-output.schema.json", log.string()},
                         dir_, "schema", std::chrono::seconds(120)),
              0)
        << read_text(dir_ / "schema.out") << read_text(dir_ / "schema.err");
    EXPECT_GT(std::atoi(read_text(dir_ / "schema.out").c_str()), 1000) << read_text(dir_ / "schema.out");
    const std::string text = read_text(log);
    for (const char* detector : {"\"detector\":\"lidar3d\"", "\"detector\":\"legs2d\"", "\"detector\":\"upper_body_rgbd\""})
      EXPECT_NE(text.find(detector), std::string::npos) << detector;
  }
  const json& p = run.status["perception"];
  // The camera streamed, went away at frame 300 and came back: two connections, a disconnect.
  EXPECT_NE(run.replay_out.find("served "), std::string::npos) << run.replay_out;
  const json& x = p["xtion"];
  EXPECT_TRUE(x["enabled"].get<bool>());
  EXPECT_GE(x["connects"].get<int>(), 2) << x.dump();
  EXPECT_GE(x["disconnects"]["device_lost"].get<int>() + x["disconnects"]["frame_timeout"].get<int>(), 1) << x.dump();
  EXPECT_GT(x["frames"].get<std::uint64_t>(), 600u) << x.dump();
  // Every accepted frame went through the upper-body detector (or was counted), which found people.
  const json& bodies = p["upper_body"];
  EXPECT_TRUE(bodies["enabled"].get<bool>());
  // (the replay ended half a second before the status was read: the queue has drained)
  EXPECT_EQ(bodies["frames"].get<std::uint64_t>(), x["pushed"].get<std::uint64_t>()) << bodies.dump() << x.dump();
  EXPECT_GT(bodies["detections"].get<std::uint64_t>(), 50u) << bodies.dump();
  EXPECT_GT(p["merge"]["added"]["upper_body_rgbd"].get<std::uint64_t>(), 600u) << p["merge"].dump();
  EXPECT_GT(p["legs"]["detections"].get<std::uint64_t>(), 500u) << p["legs"].dump();
  // It learned in the "all" mode.
  EXPECT_GE(p["learner"]["iteration"].get<int>(), 1) << p["learner"].dump();
  // Fused tracks: some track took in the camera's detections and the 3D detector's.
  std::size_t with_camera = 0;
  for (const json& doc : run.tracks) {
    for (const json& t : doc["tracks"]) with_camera += t["seen_by"].contains("upper_body_rgbd") && t["seen_by"].contains("lidar3d");
  }
  EXPECT_GT(with_camera, 20u);
}

// Mean speed over the published states of tracks with enough updates to have a velocity, and
// the number of such states.
std::pair<double, std::size_t> mean_track_speed(const std::vector<json>& docs) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const json& doc : docs) {
    for (const json& t : doc["tracks"]) {
      if (t["updates"].get<int>() < 40) continue;
      sum += std::hypot(t["vx"].get<double>(), t["vy"].get<double>());
      ++n;
    }
  }
  return {n ? sum / static_cast<double>(n) : 0.0, n};
}

// Where the leg frames sit against the 3D frames of one run, compared with another run of the
// same recording: the median of (leg stamp in b - the same leg frame's stamp in a) minus the
// median of the same for the 3D frames. 0 when the Hokuyo joined the same timeline. Leg frames
// are matched by their detections (identical in both runs: the same scans). A 3D frame is matched
// to the frame of the other run that shares most of its detections (the same position to the
// millimetre), uniquely: which odometry messages had arrived when a revolution was segmented
// against the static map depends on the replay's speed, so a few clusters differ; and a
// revolution a busy machine dropped in one run is left out, not paired with the next.
std::optional<double> leg_shift_s(const std::vector<json>& a, const std::vector<json>& b) {
  struct Frame {
    std::int64_t stamp_ns = 0;
    std::string content;                          // the detections without their running cluster ids
    std::vector<std::pair<double, double>> xy;    // their positions
  };
  const auto frames = [](const std::vector<json>& docs, const char* detector) {
    std::vector<Frame> out;
    for (const json& d : docs) {
      if (d["detector"] != detector || d["detections"].empty()) continue;
      Frame f;
      f.stamp_ns = d["stamp_ns"].get<std::int64_t>();
      json content = d["detections"];
      for (json& detection : content) {
        detection.erase("cluster_id");
        f.xy.emplace_back(detection["x"].get<double>(), detection["y"].get<double>());
      }
      f.content = content.dump();
      out.push_back(std::move(f));
    }
    return out;
  };
  const auto median = [](std::vector<std::int64_t> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return static_cast<double>(v[v.size() / 2]) * 1e-9;
  };
  std::vector<std::int64_t> legs, lidar;
  std::map<std::string, std::int64_t> legs_a;
  for (const Frame& f : frames(a, "legs2d")) legs_a[f.content] = f.stamp_ns;
  for (const Frame& f : frames(b, "legs2d"))
    if (const auto it = legs_a.find(f.content); it != legs_a.end()) legs.push_back(f.stamp_ns - it->second);
  const std::vector<Frame> lidar_a = frames(a, "lidar3d");
  const auto shared = [](const Frame& x, const Frame& y) {
    std::size_t n = 0;
    for (const auto& p : x.xy) {
      for (const auto& q : y.xy) {
        if (std::abs(p.first - q.first) < 5e-4 && std::abs(p.second - q.second) < 5e-4) {
          ++n;
          break;
        }
      }
    }
    return n;
  };
  std::set<const Frame*> used;  // each frame of `a` is matched once at most
  for (const Frame& fb : frames(b, "lidar3d")) {
    std::size_t best = 0, ties = 0;
    const Frame* match = nullptr;
    for (const Frame& fa : lidar_a) {
      if (used.count(&fa) != 0) continue;
      const std::size_t n = shared(fb, fa);
      if (n > best) {
        best = n;
        ties = 0;
        match = &fa;
      } else if (n == best) {
        ++ties;
      }
    }
    if (match != nullptr && ties == 0 && best >= 3 && 10 * best >= 7 * std::max(fb.xy.size(), match->xy.size())) {
      lidar.push_back(fb.stamp_ns - match->stamp_ns);
      used.insert(match);
    }
  }
  if (legs.size() < 100 || lidar.size() < 100) return std::nullopt;
  return median(legs) - median(lidar);
}

TEST_F(MultisensorTest, ATenTimesFasterReplayGivesTheRecordedSpeeds) {
  // TCP this time (the UTM-30LX-EW's transport), the sensor on an ephemeral-ish free port.
  const std::uint16_t port1 = free_udp_port(), port10 = free_udp_port();
  // Queues and the merge window sized for ten times the data rate on a busy machine: a frame
  // dropped or merged late changes which tracks there are, and the comparison is about time.
  const std::vector<std::string> roomy = {"detection.queue_capacity=128", "tracker.queue_capacity=512",
                                          "hokuyo.queue_capacity=1024", "legs.queue_capacity=1024",
                                          "tracker.reorder_window_s=10", "tracker.idle_after_s=20",
                                          // No retraining in either run: a model that finished in one
                                          // run and not yet in the other changes the 3D detections.
                                          "learner.batch_positives=100000", "learner.batch_negatives=100000"};
  const ReplayRun normal = replay("speed1", 1.0, "tcp:127.0.0.1:" + std::to_string(port1),
                                  "tcp:127.0.0.1:" + std::to_string(port1), roomy);
  const ReplayRun fast = replay("speed10", 10.0, "tcp:127.0.0.1:" + std::to_string(port10),
                                "tcp:127.0.0.1:" + std::to_string(port10), roomy);
  const auto [speed1, n1] = mean_track_speed(normal.tracks);
  const auto [speed10, n10] = mean_track_speed(fast.tracks);
  std::printf("mean track speed: %.4f m/s at 1x (%zu states), %.4f m/s at 10x (%zu states), ratio %.4f\n", speed1,
              n1, speed10, n10, speed1 > 0 ? speed10 / speed1 : 0.0);
  for (const ReplayRun* r : {&normal, &fast}) {
    const json& p = r->status["perception"];
    std::printf("hokuyo scans %s drops %s, legs %s, merge %s, tracking frames %s\n", p["hokuyo"]["scans"].dump().c_str(),
                p["hokuyo"]["queue_drops"].dump().c_str(), p["legs"]["scans"].dump().c_str(), p["merge"].dump().c_str(),
                p["tracking"]["frames"].dump().c_str());
  }
  // Every revolution was accounted for (replay() waited for it: processed, or dropped on a full
  // queue; a busy machine may drop some at 10x, and how many is a benchmark's figure, not this
  // test's), and neither run retrained.
  for (const ReplayRun* r : {&normal, &fast}) {
    const json& p = r->status.at("perception");
    EXPECT_GT(p.at("detection").at("revolutions_processed").get<std::uint64_t>(), 0u) << p.at("detection").dump();
    EXPECT_EQ(p.at("learner").at("model_iteration").get<int>(), -1) << p.at("learner").dump();
  }
  // The Hokuyo connected after the replay had begun and joined the data's timeline, not the
  // host's: its scans sit where they sat at 1x against the VLP-16's revolutions. Before the lead
  // came from every VLP-16 packet's stamp against its arrival, carried on at the measured rate,
  // it came from revolution ends and the scans sat early: 0.15 s on an idle machine (15 cm at
  // walking speed), 0.25 s on a busy one. Now within 0.01 s idle. What remains on a busy machine
  // is the Hokuyo's own receive times read late (its reading thread woken late), ten times over
  // at 10x, and lateness only puts scans later: +0.04 to +0.08 s with three processes spinning
  // on two cores. Hence the bounds: early at most 0.05 s (the old fault), late at most 0.2 s.
  const std::optional<double> shift = leg_shift_s(normal.detections, fast.detections);
  ASSERT_TRUE(shift.has_value());
  std::printf("leg frames against the 3D frames at 10x vs 1x: %+.4f s\n", *shift);
  EXPECT_GT(*shift, -0.05);
  EXPECT_LT(*shift, 0.2);
  ASSERT_GT(n1, 1000u);
  ASSERT_GT(n10, 500u);  // a busy machine may drop some frames at 10x, never most
  EXPECT_GT(speed1, 0.2);
  // The fault this guards against stamps the data at their arrival pace: speeds ten times the
  // recorded ones (or a tenth). The slew limit bends intervals by at most 200 ppm. What a busy
  // machine adds is frames dropped or merged late at 10x, which changes which tracks there are:
  // 0.947 was seen once with two fuzzers and a build beside the test, 0.989 in the last full run.
  EXPECT_NEAR(speed10 / speed1, 1.0, 0.1);
}

// The field faults at the daemon's level: the Hokuyo is absent when motld starts, appears (a
// simulator serving it over a pty, as a USB replug), and is unplugged again, while the VLP-16
// streams throughout. motld keeps detecting with the VLP-16, says so in /status, reconnects
// without a tight loop, and its leg detection resumes.
TEST_F(MultisensorTest, KeepsDetectingWithTheVlp16WhileTheHokuyoComesAndGoes) {
  const fs::path work = dir_ / "absent";
  fs::create_directories(work);
  const std::string tty = (work / "ttyACM0").string();
  const fs::path ready = work / "motld.ready";
  const pid_t motld = spawn(motld_command(MOTLD_PATH, work, ready,
                                          {"hokuyo.enabled=true", "hokuyo.address=serial:" + tty,
                                           "hokuyo.reconnect_min_s=0.2", "hokuyo.reconnect_max_s=1",
                                           "labels.mode=3d+2d", "status.log_interval_s=1"}),
                            work / "motld.out", work / "motld.err");
  ASSERT_GT(motld, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(10))) << read_text(work / "motld.err");
  const auto ports = read_key_values(ready);
  const auto status_port = static_cast<std::uint16_t>(std::stoi(ports.at("status_port")));
  auto status = [&] { return json::parse(http_get(status_port, "/status"), nullptr, false); };
  // The VLP-16 alone, live from the simulator, for the whole test.
  const pid_t vlp = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                           "--seed", "32", "--duration", "24", "--live", "127.0.0.1:" + ports.at("vlp16_port"),
                           "--position-port", ports.at("vlp16_position_port"), "--odom-port", ports.at("odometry_port"),
                           "--quiet"},
                          work / "vlp.out", work / "vlp.err");
  ASSERT_GT(vlp, 0);
  // 1. No Hokuyo: the 3D loop runs, the report is degraded and names the Hokuyo, attempts back off.
  json s;
  EXPECT_TRUE(poll_until(
      [&] {
        s = status();
        return !s.is_discarded() && s["health"]["state"] == "degraded" &&
               s["perception"]["detection"]["revolutions_processed"].get<int>() > 20;
      },
      std::chrono::seconds(20)))
      << s.dump();
  bool named = false;
  for (const json& problem : s["health"]["problems"]) named = named || problem.get<std::string>().rfind("hokuyo", 0) == 0;
  EXPECT_TRUE(named) << s["health"].dump();
  EXPECT_NE(s["perception"]["hokuyo"]["state"], "streaming");
  const double absent_s = 4.0;
  std::this_thread::sleep_for(std::chrono::duration<double>(absent_s));
  s = status();
  // Back-off from 0.2 s doubling to 1 s: a handful of attempts in ~6 s, not a tight loop.
  const int attempts = s["perception"]["hokuyo"]["disconnects"]["open_failed"].get<int>();
  EXPECT_GE(attempts, 3) << s["perception"]["hokuyo"].dump();
  EXPECT_LE(attempts, 20) << s["perception"]["hokuyo"].dump();
  // 2. Plugged in: a simulated UTM-30LX on the pty; motld finds it and detects legs.
  const pid_t hokuyo = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                              "--seed", "32", "--duration", "6", "--live", "127.0.0.1:" + std::to_string(free_udp_port()),
                              "--odom-port", "0", "--hokuyo", "pty:" + tty, "--quiet"},
                             work / "hokuyo.out", work / "hokuyo.err");
  ASSERT_GT(hokuyo, 0);
  EXPECT_TRUE(poll_until(
      [&] {
        s = status();
        return !s.is_discarded() && s["perception"]["hokuyo"]["state"] == "streaming" &&
               s["perception"]["legs"]["scans"].get<int>() > 40;
      },
      std::chrono::seconds(10)))
      << s["perception"]["hokuyo"].dump() << read_text(work / "hokuyo.err");
  const int revolutions_before = s["perception"]["detection"]["revolutions_processed"].get<int>();
  // 3. Unplugged (the simulator exits, the pty goes away): back to backing off, the VLP-16 goes on.
  const int hokuyo_status = wait_for(hokuyo, std::chrono::seconds(30));
  EXPECT_TRUE(hokuyo_status != -1 && WIFEXITED(hokuyo_status) && WEXITSTATUS(hokuyo_status) == 0)
      << read_text(work / "hokuyo.err");
  EXPECT_TRUE(poll_until(
      [&] {
        s = status();
        return !s.is_discarded() && s["perception"]["hokuyo"]["state"] != "streaming" &&
               s["perception"]["detection"]["revolutions_processed"].get<int>() > revolutions_before + 20;
      },
      std::chrono::seconds(15)))
      << s.dump();
  EXPECT_GE(s["perception"]["hokuyo"]["connects"].get<int>(), 1);
  const json& d = s["perception"]["hokuyo"]["disconnects"];
  EXPECT_GE(d["eof"].get<int>() + d["io_error"].get<int>() + d["scan_timeout"].get<int>(), 1) << d.dump();
  // The VLP-16 kept its pace while the Hokuyo came and went: at most one revolution in twenty
  // dropped (a loaded machine may drop a few, counted; zero loss is a benchmark figure).
  EXPECT_LE(s["perception"]["detection"]["revolutions_dropped"].get<int>() * 20,
            s["perception"]["detection"]["revolutions_received"].get<int>())
      << s["perception"]["detection"].dump();
  const int vlp_status = wait_for(vlp, std::chrono::seconds(60));
  EXPECT_TRUE(vlp_status != -1 && WIFEXITED(vlp_status)) << read_text(work / "vlp.err");
  ::kill(motld, SIGTERM);
  const int motld_status = wait_for(motld, std::chrono::seconds(20));
  EXPECT_TRUE(motld_status != -1 && WIFEXITED(motld_status) && WEXITSTATUS(motld_status) == 0)
      << read_text(work / "motld.err");
}

}  // namespace
