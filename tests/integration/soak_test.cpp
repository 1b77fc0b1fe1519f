// Soak: motld fed live by `motl sim` (VLP-16 and odometry at real-time pace) for SOAK_SECONDS
// (default 30) through a fault-injecting UDP proxy, while hostile datagrams arrive on its ports.
// Faults, spread over the run (each one a field failure seen before):
//   loss burst       200 data packets dropped
//   reorder + dups   neighbouring packets swapped, every 10th sent twice, for 2 s
//   clock reset      the sensor's µs-past-the-hour counter steps back 10 minutes (a reboot; at
//                    SOAK_SPEED 1 only)
//   hostile odometry far-future, far-past and absurd odometry messages (one used to poison the buffer)
//   broken state dir the state directory becomes a file (disk gone), then comes back
//   disk full        every save's write fails with ENOSPC (/dev/full), then space comes back
//   slowloris        more idle /status connections than the cap, sending a byte at a time
//   Hokuyo unplug    the simulator drops the pty client once (a USB cable pulled and put back)
//   camera unplug    the Xtion is gone for 2 s (the simulator's OpenNI2 plugin socket)
//   (the Hokuyo streams over the simulator's pty and the Xtion through the real libOpenNI2 and
//   MOTL's driver plugin throughout; motld learns in the "all" mode)
//   SIGKILL          motld killed during a save (held by a test hook once its temp file is
//                    written, before the rename), then restarted on the same state directory
// After each fault, tracking must go on within a bound (frames tracked and tracks born grow), no
// model or sample file may be lost or corrupt, memory must level off, every hostile datagram is
// counted, and at the end motld must stop cleanly. Run longer with SOAK_SECONDS=3600 ctest -L soak,
// and over more simulated time with SOAK_SPEED=3 (the simulator's pace).

#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "motl/daemon/model_store.hpp"
#include "motl/drivers/odometry_codec.hpp"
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

int bound_udp_socket(std::uint16_t& port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  int big = 8 << 20;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  socklen_t size = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size);
  port = ntohs(a.sin_port);
  return fd;
}

// Between the simulator and motld: VLP-16 data and odometry pass through, with the fault asked
// for applied to the data. Forwarding targets can change (motld restarted on new ports).
class FaultProxy {
 public:
  enum class Fault { kNone, kLossBurst, kReorder };

  FaultProxy() {
    data_fd_ = bound_udp_socket(data_port_);
    odometry_fd_ = bound_udp_socket(odometry_port_);
    thread_ = std::thread([this] { run(); });
  }
  ~FaultProxy() {
    stop_ = true;
    thread_.join();
    ::close(data_fd_);
    ::close(odometry_fd_);
  }
  std::uint16_t data_port() const { return data_port_; }
  std::uint16_t odometry_port() const { return odometry_port_; }
  void target(std::uint16_t data, std::uint16_t odometry) {
    to_data_ = data;
    to_odometry_ = odometry;
  }
  void inject(Fault fault, int packets) {
    remaining_ = packets;
    fault_ = fault;
  }
  // From now on every data packet's sensor clock is `back_us` behind (a sensor reboot).
  void step_clock_back(std::uint32_t back_us) { clock_back_us_ = back_us; }
  std::uint64_t forwarded() const { return forwarded_; }

 private:
  void forward(std::uint16_t port, const std::uint8_t* bytes, std::size_t size) {
    send_udp(port, bytes, size);
    ++forwarded_;
  }
  void run() {
    std::vector<std::uint8_t> buffer(2048), held;
    pollfd fds[2] = {{data_fd_, POLLIN, 0}, {odometry_fd_, POLLIN, 0}};
    while (!stop_) {
      if (::poll(fds, 2, 50) <= 0) continue;
      if (fds[1].revents != 0) {
        const ssize_t n = ::recv(odometry_fd_, buffer.data(), buffer.size(), 0);
        if (n > 0) forward(to_odometry_, buffer.data(), static_cast<std::size_t>(n));
      }
      if (fds[0].revents == 0) continue;
      const ssize_t n = ::recv(data_fd_, buffer.data(), buffer.size(), 0);
      if (n <= 0) continue;
      const auto size = static_cast<std::size_t>(n);
      if (size == 1206 && clock_back_us_ != 0) {  // the timestamp, µs past the hour, at byte 1200
        std::uint32_t us = 0;
        std::memcpy(&us, buffer.data() + 1200, 4);
        us = static_cast<std::uint32_t>((static_cast<std::uint64_t>(us) + 3'600'000'000u - clock_back_us_) % 3'600'000'000u);
        std::memcpy(buffer.data() + 1200, &us, 4);
      }
      const Fault fault = remaining_ > 0 ? fault_.load() : Fault::kNone;
      if (fault != Fault::kNone) --remaining_;
      if (fault == Fault::kLossBurst) continue;
      if (fault == Fault::kReorder) {
        if (held.empty()) {
          held.assign(buffer.begin(), buffer.begin() + n);  // sent after the next one
          continue;
        }
        forward(to_data_, buffer.data(), size);
        forward(to_data_, held.data(), held.size());
        if (remaining_ % 10 == 0) forward(to_data_, held.data(), held.size());  // a duplicate
        held.clear();
        continue;
      }
      if (!held.empty()) {
        forward(to_data_, held.data(), held.size());
        held.clear();
      }
      forward(to_data_, buffer.data(), size);
    }
  }

  int data_fd_ = -1, odometry_fd_ = -1;
  std::uint16_t data_port_ = 0, odometry_port_ = 0;
  std::atomic<std::uint16_t> to_data_{0}, to_odometry_{0};
  std::atomic<Fault> fault_{Fault::kNone};
  std::atomic<int> remaining_{0};
  std::atomic<std::uint32_t> clock_back_us_{0};
  std::atomic<std::uint64_t> forwarded_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class Soak {
 public:
  explicit Soak(fs::path dir) : dir_(std::move(dir)), position_port_(free_udp_port()) {}
  ~Soak() {  // a failed assertion must not leave motld running
    if (pid > 0 && wait_for(pid, std::chrono::milliseconds(0)) == -1) {
      ::kill(pid, SIGKILL);
      wait_for(pid, std::chrono::seconds(10));
    }
  }

  // Starts (or restarts) motld on the same state directory and fixed position port.
  bool start(const std::string& name) {
    const fs::path ready = dir_ / (name + ".ready");
    std::vector<std::string> args = motld_command(MOTLD_PATH, dir_, ready,
                                                  {"detection.sensor_x_m=0.1", "detection.sensor_z_m=0.85",
                                                   "learner.batch_positives=50", "learner.batch_negatives=50",
                                                   "learner.max_iterations=100000", "learner.halt_on_stability=false",
                                                   "learner.save_every_samples=20", "status.client_timeout_s=1",
                                                   // The Hokuyo on the simulator's pty and the Xtion on
                                                   // its plugin socket, teaching in "all".
                                                   "hokuyo.enabled=true", "hokuyo.address=serial:" + tty(),
                                                   "hokuyo.mount_x_m=0.25", "hokuyo.reconnect_min_s=0.2",
                                                   "hokuyo.reconnect_max_s=1", "xtion.enabled=true",
                                                   "xtion.uri=motl-sim://xtion" + camera(), "xtion.reconnect_min_s=0.1",
                                                   "xtion.reconnect_max_s=0.5", "xtion.frame_timeout_s=0.5",
                                                   "labels.mode=all"});
    for (std::size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i + 1].rfind("vlp16.position_port=", 0) == 0) args[i + 1] = "vlp16.position_port=" + std::to_string(position_port_);
    // The test hook that holds a save once its temp file is written (the SIGKILL lands there).
    pid = spawn(args, dir_ / (name + ".out"), dir_ / (name + ".err"), {"MOTL_TEST_STALL=save:" + hold_save().string()});
    log = dir_ / (name + ".err");
    if (pid <= 0 || !poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(30))) return false;
    auto ports = read_key_values(ready);
    status_port = static_cast<std::uint16_t>(std::stoi(ports["status_port"]));
    data_port = static_cast<std::uint16_t>(std::stoi(ports["vlp16_port"]));
    odometry_port = static_cast<std::uint16_t>(std::stoi(ports["odometry_port"]));
    return true;
  }
  std::string status() const { return http_get(status_port, "/status"); }
  std::string tty() const { return (dir_ / "ttyACM0").string(); }
  fs::path hold_save() const { return dir_ / "hold-save"; }
  // A save's temp file in the state directory (a save in progress, or one a kill left behind).
  bool save_in_progress() const {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir_ / "state", ec))
      if (entry.path().filename().string().find(".tmp.") != std::string::npos) return true;
    return false;
  }
  std::string camera() const { return (dir_ / "xtion.sock").string(); }
  long long tracking(const std::string& key) const {
    const std::string s = status();
    const std::size_t at = s.find("\"tracking\":", s.find("\"perception\":"));
    return at == std::string::npos ? -1 : json_number(s, key, at);
  }
  // Tracking goes on: within `bound`, frames are tracked and new tracks are born.
  bool tracking_resumes(std::chrono::seconds bound) const {
    const long long frames = tracking("frames"), born = tracking("tracks_born");
    return poll_until([&] { return tracking("frames") >= frames + 10 && tracking("tracks_born") > born; }, bound);
  }

  fs::path dir_;
  std::uint16_t position_port_;
  pid_t pid = -1;
  fs::path log;
  std::uint16_t status_port = 0, data_port = 0, odometry_port = 0;
};

TEST(SoakTest, KeepsTrackingThroughFieldFaultsWithoutLossLeaksOrCorruption) {
  const char* env = std::getenv("SOAK_SECONDS");
  const int seconds = env != nullptr ? std::max(30, std::atoi(env)) : 30;
  // SOAK_SPEED: the simulator's pace, X times real time (motld runs on data time), so that an
  // hour's run covers hours of simulated time. Faults are timed in wall time; the sensors' own
  // faults (counted in frames and scans) are scaled to fall at the same point of the run.
  const char* speed_env = std::getenv("SOAK_SPEED");
  const double speed = speed_env != nullptr ? std::clamp(std::atof(speed_env), 1.0, 10.0) : 1.0;
  const auto data_s = [speed](double wall_s) { return std::to_string(static_cast<long long>(speed * wall_s)); };
  const fs::path dir = make_temp_dir("motl-soak");
  ASSERT_FALSE(dir.empty());
  Soak soak(dir);
  ASSERT_TRUE(soak.start("first")) << read_text(soak.log);
  FaultProxy proxy;
  proxy.target(soak.data_port, soak.odometry_port);
  const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                           "--seed", "5", "--duration", data_s(2 * seconds + 120), "--speed", std::to_string(speed),
                           "--live",
                           "127.0.0.1:" + std::to_string(proxy.data_port()), "--position-port",
                           std::to_string(soak.position_port_), "--odom-port", std::to_string(proxy.odometry_port()),
                           "--hokuyo", "pty:" + soak.tty(), "--xtion", "--xtion-socket", soak.camera(),
                           // In frames and scans of data time: the camera (30 Hz) goes a quarter
                           // into the run, the Hokuyo's (40 Hz) cable a third in; both before the SIGKILL.
                           "--xtion-fault", "unplug=" + data_s(30.0 * seconds / 4), "--hokuyo-fault",
                           "disconnect=" + data_s(40.0 * seconds / 3), "--quiet"},
                          dir / "sim.out", dir / "sim.err");
  ASSERT_GT(sim, 0);
  const std::shared_ptr<void> stop_sim(nullptr, [sim](void*) {
    ::kill(sim, SIGTERM);
    wait_for(sim, std::chrono::seconds(10));
  });
  const auto bound = std::chrono::seconds(10);  // generous for a loaded machine; ~1 s when idle
  std::mt19937 rng(11);
  int garbage = 0;
  auto hostile = [&] {
    for (int i = 0; i < 5; ++i, ++garbage) send_garbage(i % 2 == 0 ? soak.data_port : soak.odometry_port, rng);
  };
  // Ten phases of SOAK_SECONDS / 10 each, counted from the end of the previous fault's recovery
  // (so that a loaded machine stretches the run instead of skipping phases).
  const auto phase = std::chrono::milliseconds(seconds * 100);
  std::vector<long> first_rss;  // the first motld's RSS, sampled between the faults
  auto next_phase = [&](std::chrono::milliseconds length) {  // sends garbage meanwhile
    const auto until = Clock::now() + length;
    while (Clock::now() < until) {
      hostile();
      first_rss.push_back(resident_kib(soak.pid));
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  };
  // Memory levels off: the largest RSS of the second half of `rss` within a quarter of the first
  // half's largest.
  auto levels_off = [](const std::vector<long>& rss, const char* life) {
    ASSERT_GE(rss.size(), 4u) << life;
    const long early = *std::max_element(rss.begin(), rss.begin() + static_cast<std::ptrdiff_t>(rss.size() / 2));
    const long late = *std::max_element(rss.end() - static_cast<std::ptrdiff_t>(rss.size() / 2), rss.end());
    EXPECT_LT(late, early + early / 4) << life << ": RSS early " << early << " KiB, late " << late << " KiB";
  };
  struct Recovery {
    const char* fault;
    bool resumed;
  };
  std::vector<Recovery> recoveries;
  auto recovered = [&](const char* fault) {
    const auto t0 = Clock::now();
    const bool ok = soak.tracking_resumes(bound);
    std::printf("soak: %-16s tracking resumed %s after %.2f s\n", fault, ok ? "" : "NOT",
                std::chrono::duration<double>(Clock::now() - t0).count());
    recoveries.push_back({fault, ok});
  };

  ASSERT_TRUE(soak.tracking_resumes(std::chrono::seconds(30))) << soak.status() << read_text(soak.log);
  next_phase(phase);
  proxy.inject(FaultProxy::Fault::kLossBurst, 200);
  recovered("loss burst");
  next_phase(phase);
  proxy.inject(FaultProxy::Fault::kReorder, 1500);
  recovered("reorder + dups");
  next_phase(phase);
  // At SOAK_SPEED > 1 the data run ahead of the host clock, odometry and the other sensors with
  // them; a clock step of the VLP-16 alone then has no counterpart in the field (a replay started
  // again steps every sensor), and motld maps the new timeline to the host clock, away from the
  // others. The step is a real-time fault, tested at 1x, the default.
  const bool clock_fault = speed == 1.0;
  if (clock_fault) {
    proxy.step_clock_back(600'000'000);
    recovered("clock reset");
    next_phase(phase);
  }
  {
    motl::Odometry bad;
    // An hour off the data timeline either way, then an absurd pose on it. The timeline is the
    // last revolution's end (at SOAK_SPEED > 1 ahead of the host clock by what the run gained).
    const std::string before = soak.status();
    const std::int64_t now = json_number(before, "end_ns", before.find("\"last_revolution\":"));
    const std::int64_t hour = 3'600'000'000'000;
    for (const std::int64_t stamp : {now + hour, now - hour, now}) {
      bad.stamp_ns = stamp;
      bad.x_m = stamp == now ? 1e9 : 0.0;
      const auto b = motl::odometry::encode(bad, 7);
      send_udp(soak.odometry_port, b.data(), b.size());
    }
  }
  recovered("hostile odometry");
  next_phase(phase);
  const fs::path state = dir / "state", moved = dir / "state.away";
  fs::rename(state, moved);
  { std::ofstream(state.string()) << "the disk is gone"; }
  std::string broken;
  // Learning never halts here (max_iterations, no stability halt), so saves keep coming: one is
  // attempted whenever 20 new samples are stored, and it must fail (a training in progress holds
  // the learner meanwhile, longer on a loaded machine, where SCHED_IDLE waits: hence the bound).
  const bool save_failed = poll_until(
      [&] {
        broken = soak.status();
        return broken.find("\"saving_failed\":true") != std::string::npos;
      },
      std::chrono::seconds(120));
  EXPECT_TRUE(save_failed) << "no save reached the broken state directory\n" << broken;
  fs::remove(state);
  fs::rename(moved, state);
  recovered("broken state dir");
  next_phase(phase);
  {
    // A full disk: every save's write fails with ENOSPC (its temp file is made a link to
    // /dev/full, again after each failed save removed it), then the space comes back.
    std::atomic<bool> full{true};
    const std::string pid = std::to_string(soak.pid);
    const auto temp = [&](const char* name) { return dir / "state" / (std::string(name) + ".tmp." + pid); };
    std::thread filler([&] {
      while (full.load()) {
        for (const char* name : {"samples.bin", "model.bin"}) {
          std::error_code ec;
          if (!fs::is_symlink(temp(name), ec)) fs::create_symlink("/dev/full", temp(name), ec);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    std::string during;
    const bool enospc = poll_until(
        [&] {
          during = soak.status();
          return during.find("\"saving_failed\":true") != std::string::npos &&
                 read_text(soak.log).find(".tmp." + pid + ": No space left on device") != std::string::npos;
        },
        std::chrono::seconds(120));
    full = false;
    filler.join();
    for (const char* name : {"samples.bin", "model.bin"}) {
      std::error_code ec;
      if (fs::is_symlink(temp(name), ec)) fs::remove(temp(name), ec);
    }
    EXPECT_TRUE(enospc) << "no save met the full disk\n" << during;
    // Saved again once there is space (after the back-off).
    EXPECT_TRUE(poll_until([&] { return soak.status().find("\"saving_failed\":false") != std::string::npos; },
                           std::chrono::seconds(90)))
        << soak.status();
  }
  recovered("disk full");
  next_phase(phase);
  {
    std::vector<int> slow;
    for (int i = 0; i < 40; ++i) {
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(soak.status_port);
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) ::send(fd, "G", 1, MSG_NOSIGNAL);
      slow.push_back(fd);
    }
    recovered("slowloris");
    // The cap frees at the slow clients' deadline: the operator gets in again.
    EXPECT_TRUE(poll_until([&] { return soak.status().find("\"perception\":") != std::string::npos; },
                           std::chrono::seconds(10)));
    for (const int fd : slow) ::close(fd);
  }
  next_phase(phase);
  // RSS over the first motld's life, sampled until here: memory must level off.
  const long rss_before_kill = resident_kib(soak.pid);
  levels_off(first_rss, "before the kill");
  {
    // The first motld saw each fault and counted it.
    const std::string before = soak.status();
    const std::size_t odometry = before.find("\"odometry\":", before.find("\"perception\":"));
    {
      const std::size_t p = before.find("\"perception\":");
      std::printf("soak: first motld: %lld revolutions (%lld dropped), %lld Hokuyo scans, %lld depth frames (%lld "
                  "dropped), %lld positives and %lld negatives stored, model iteration %lld\n",
                  json_number(before, "revolutions_received", p), json_number(before, "revolutions_dropped", p),
                  json_number(before, "scans", before.find("\"hokuyo\":", p)),
                  json_number(before, "frames", before.find("\"xtion\":", p)),
                  json_number(before, "queue_drops", before.find("\"xtion\":", p)),
                  json_number(before, "positives_seen", p), json_number(before, "negatives_seen", p),
                  json_number(before, "model_iteration", p));
    }
    EXPECT_EQ(json_number(before, "clock_resets"), clock_fault ? 1 : 0) << before;
    // Live, the clock reset maps to the host clock again: the data timeline goes on, the tracker
    // does not restart (that is for a replay run again faster than real time).
    EXPECT_EQ(json_number(before, "timeline_restarts"), 0) << before;
    EXPECT_GE(json_number(before, "lost_packets"), 200) << before;
    EXPECT_GE(json_number(before, "reordered"), 100) << before;
    EXPECT_EQ(json_number(before, "stamp_future", odometry), 1) << before;
    EXPECT_EQ(json_number(before, "stamp_past", odometry), 1) << before;
    EXPECT_EQ(json_number(before, "implausible", odometry), 1) << before;
    EXPECT_GE(json_number(before, "refused", before.find("\"status_server\":")), 1) << before;
    // Both unplugs were seen and recovered from: each sensor reconnected and streams again.
    const std::size_t hokuyo = before.find("\"hokuyo\":", before.find("\"perception\":"));
    const std::size_t xtion = before.find("\"xtion\":", before.find("\"perception\":"));
    EXPECT_GE(json_number(before, "reconnects", hokuyo), 1) << before.substr(hokuyo, 500);
    EXPECT_GE(json_number(before, "reconnects", xtion), 1) << before.substr(xtion, 500);
    EXPECT_TRUE(poll_until(
        [&] {
          const std::string now = soak.status();
          const std::size_t p = now.find("\"perception\":");
          return now.find("\"state\":\"streaming\"", now.find("\"hokuyo\":", p)) != std::string::npos &&
                 now.find("\"state\":\"streaming\"", now.find("\"xtion\":", p)) != std::string::npos;
        },
        bound))
        << soak.status();
  }
  // SIGKILL during a save: the next save is held once its temp file is written and synced, not
  // yet renamed into place (MOTL_TEST_STALL=save:FILE), and motld is killed there.
  { std::ofstream(soak.hold_save().string()) << "hold\n"; }
  EXPECT_TRUE(poll_until([&] { return soak.save_in_progress(); }, std::chrono::seconds(120)))
      << "no save began\n" << soak.status();
  ::kill(soak.pid, SIGKILL);
  wait_for(soak.pid, std::chrono::seconds(10));
  fs::remove(soak.hold_save());
  EXPECT_TRUE(soak.save_in_progress());  // the dead save's temp file is left behind
  ASSERT_TRUE(soak.start("second")) << read_text(soak.log);
  EXPECT_FALSE(soak.save_in_progress()) << "the restart did not remove the dead save's temp file";
  EXPECT_NE(read_text(soak.log).find("left by an interrupted save"), std::string::npos) << read_text(soak.log);
  proxy.target(soak.data_port, soak.odometry_port);
  recovered("SIGKILL restart");
  std::vector<long> rss;
  for (const auto until = Clock::now() + std::max<std::chrono::milliseconds>(3 * phase, std::chrono::seconds(6));
       Clock::now() < until;) {
    hostile();
    rss.push_back(resident_kib(soak.pid));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }

  const std::string s = soak.status();
  const std::size_t perception = s.find("\"perception\":");
  for (const Recovery& r : recoveries) EXPECT_TRUE(r.resumed) << r.fault << "\n" << s;
  // The restart kept what was learned: the saved samples were loaded, none was corrupt.
  EXPECT_GE(json_number(s, "positives_seen", perception), 1) << s;
  EXPECT_EQ(read_text(soak.log).find("learner: refused"), std::string::npos) << read_text(soak.log);
  // Hostile datagrams after the restart are each counted (the ones before died with motld).
  const std::size_t odometry = s.find("\"odometry\":", perception);
  const long long refused = json_number(s, "total", s.find("\"drops\":")) + json_number(s, "refused", odometry) +
                            json_number(s, "truncated", odometry);
  EXPECT_GE(refused, 1) << s;
  EXPECT_EQ(json_number(s, "samples_dropped", perception), 0) << s;
  // The restarted motld found the Hokuyo again (the dead one's pty client was released) and its
  // scans went through the leg detector.
  const std::size_t hokuyo = s.find("\"hokuyo\":", perception);
  EXPECT_GT(json_number(s, "connects", hokuyo), 0) << s.substr(hokuyo, 400);
  EXPECT_GT(json_number(s, "scans", hokuyo), 100) << s.substr(hokuyo, 400);
  EXPECT_GT(json_number(s, "detections", s.find("\"legs\":", perception)), 0) << s;
  // ... and the camera through OpenNI2, its frames through the upper-body detector.
  const std::size_t xtion = s.find("\"xtion\":", perception);
  EXPECT_GT(json_number(s, "connects", xtion), 0) << s.substr(xtion, 400);
  EXPECT_GT(json_number(s, "frames", xtion), 100) << s.substr(xtion, 400);
  // Memory levels off after the restart.
  levels_off(rss, "after the restart");
  std::printf("soak: %d s at %gx, %zu faults, %d hostile datagrams, %llu proxied, RSS %ld -> %ld KiB before the kill "
              "(%zu samples), %ld -> %ld KiB after the restart\n",
              seconds, speed, recoveries.size(), garbage, static_cast<unsigned long long>(proxy.forwarded()),
              first_rss.empty() ? 0L : first_rss.front(), rss_before_kill, first_rss.size(),
              rss.empty() ? 0L : rss.front(), rss.empty() ? 0L : rss.back());

  ::kill(soak.pid, SIGTERM);
  const int stopped = wait_for(soak.pid, std::chrono::seconds(60));
  if (stopped != -1) soak.pid = -1;
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(soak.log);
  // No model or sample file lost or corrupt: both load, nothing refused.
  const motl::daemon::LoadedLearnerState samples = motl::daemon::load_learner_state(dir / "state");
  EXPECT_TRUE(samples.state.has_value());
  EXPECT_TRUE(samples.refused.empty()) << samples.refused.front();
  const motl::daemon::LoadedModel model = motl::daemon::load_latest_model(dir / "state");
  EXPECT_TRUE(model.refused.empty()) << model.refused.front();
  // (A model need not exist: on a loaded machine the few trainings of a short run can all fall
  // into the faults, the broken directory, the full disk and the killed save.)
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
