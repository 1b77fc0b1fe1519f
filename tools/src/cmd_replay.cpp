// `motl replay`: sends a recording's VLP-16 datagrams over UDP at the recorded pace, e.g. to a
// running motld. The datagrams are the recorded payloads, byte for byte.

#include <netdb.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "bag_recording.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "motl/drivers/odometry_codec.hpp"
#include "motl/drivers/scip_codec.hpp"
#include "motl/drivers/scip_recording.hpp"
#include "motl/sim/scip_server.hpp"
#include "motl/sim/scip_transport.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_wire.hpp"
#include "offline_run.hpp"
#include "recorded_depth.hpp"
#include "xtion_feed.hpp"

namespace motl::tools {
namespace {

constexpr const char* kDescription =
    "Sends the UDP datagrams of a pcap (DIR means DIR/vlp16.pcap, a `motl sim` recording; --bag a ROS1\n"
    "bag's VLP-16 packets and odometry, imported into a temporary recording first) to HOST, at the\n"
    "recorded pace: record times relative to the first record, divided by X, on a monotonic clock.\n"
    "Datagrams recorded to the data port 2368 go to PORT, those to the position port 8308 to\n"
    "--position-port, any other port P to PORT + (P - 2368), keeping its offset. Prints the number of\n"
    "datagrams sent on stdout; progress on stderr every 2 s.";

constexpr int kPositionPortOffset = vlp16::kDefaultPositionPort - vlp16::kDefaultDataPort;  // 5940
constexpr auto kProgressInterval = std::chrono::seconds(2);
constexpr double kDefaultMaxGapS = 5.0;

struct ReplayArgs {
  std::string input;
  std::string bag;  // a ROS1 bag instead of input
  BagTopicOptions topics;
  BagTopics bag_topics;  // resolved by parse()
  std::string host;
  int data_port = 0;
  int position_port = -1;  // -1: data_port + kPositionPortOffset
  int odom_port = 0;       // 0: no odometry
  std::string hokuyo;      // empty: no SCIP server
  std::string xtion_socket;  // empty: no camera
  std::uint64_t xtion_unplug_after = 0, xtion_malformed_every = 0;
  double speed = 1.0;
  double max_gap_s = kDefaultMaxGapS;
  bool quiet = false;
};

// Parses the command line; returns the exit code when the program should end at once (help: 0,
// a bad argument: 2, with the message on stderr).
std::optional<int> parse(int argc, char** argv, ReplayArgs& a) {
  CLI::App app(kDescription, "motl replay");
  std::string to, xtion_fault;
  int position_port = 0;
  CLI::Option* input = app.add_option("input", a.input, "FILE.pcap or a recording directory");
  CLI::Option* bag = app.add_option("--bag", a.bag, "a ROS1 bag (velodyne_msgs/VelodyneScan on /velodyne_packets, "
                                                    "nav_msgs/Odometry on /odom, depth images for --xtion-socket) "
                                                    "instead of FILE.pcap|DIR")
                         ->check(CLI::ExistingFile)
                         ->excludes(input);
  a.topics.add(app, bag);
  app.add_option("--to", to, "destination host (name or IPv4 address) and data port, e.g. 127.0.0.1:2368")
      ->type_name("HOST:PORT")
      ->required();
  app.add_option("--speed", a.speed, "pace factor: 1 = real time (default), 10 = ten times faster, 0 = as fast as possible")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-gap", a.max_gap_s,
                 "longest jump of the recording's clock between two records that is waited for (default 5); a "
                 "longer one, forward or back (a bad timestamp, a clock step), is skipped with a warning on "
                 "stderr: the record after it goes out at once and the pace resumes from there")
      ->type_name("SECONDS");
  CLI::Option* position = app.add_option("--position-port", position_port,
                                         "destination of position packets (default PORT + 5940, which is 8308 when "
                                         "PORT is 2368)")
                              ->type_name("PORT")
                              ->check(CLI::Range(1, 65535));
  app.add_option("--odom-port", a.odom_port,
                 "also send DIR/odom.csv as odometry datagrams (README \"Odometry input\") to this port, "
                 "interleaved by time and stamped on the recorded timeline moved to the replay's start "
                 "(README \"Time\")")
      ->type_name("PORT")
      ->check(CLI::Range(1, 65535));
  app.add_option("--hokuyo", a.hokuyo,
                 "also serve DIR/hokuyo.scip as a live UTM-30LX over SCIP 2.0, a sweep every 25 ms / X: "
                 "tcp:HOST:PORT (as a UTM-30LX-EW) or pty:PATH (a pseudo-terminal linked at PATH, as "
                 "/dev/ttyACM0); the client's handshake is answered as the sensor would, scans carry their "
                 "recorded timestamps")
      ->type_name("ADDRESS");
  app.add_option("--xtion-socket", a.xtion_socket,
                 "also serve DIR/xtion.oni as a live Xtion PRO LIVE to MOTL's OpenNI2 driver plugin on this "
                 "socket (OpenNI2 lists it as motl-sim://xtionPATH; motld: xtion.uri), each frame at its "
                 "recorded receive time / X, with its recorded camera timestamp")
      ->type_name("PATH");
  app.add_option("--xtion-fault", xtion_fault,
                 "unplug=N: after N frames the camera is gone for 2 s; malformed=N: every Nth frame one the "
                 "driver must refuse")
      ->type_name("F=N");
  app.add_flag("--quiet", a.quiet, "no progress lines on stderr");
  try {
    app.parse(argc, argv);
    if (a.input.empty() && a.bag.empty()) throw std::invalid_argument("no recording given (FILE.pcap|DIR or --bag)");
    const std::size_t colon = to.rfind(':');
    if (colon == std::string::npos || colon == 0)
      throw std::invalid_argument("--to expects HOST:PORT, e.g. 127.0.0.1:2368, got '" + to + "'");
    a.host = to.substr(0, colon);
    const std::string port = to.substr(colon + 1);
    char* end = nullptr;
    const long v = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || v < 1 || v > 65535)
      throw std::invalid_argument("the --to port must be a port in [1, 65535], got '" + port + "'");
    a.data_port = static_cast<int>(v);
    if (!std::isfinite(a.speed)) throw std::invalid_argument("--speed must be a number >= 0");
    if (!std::isfinite(a.max_gap_s) || a.max_gap_s <= 0.0)
      throw std::invalid_argument("--max-gap must be a number of seconds > 0");
    if (!xtion_fault.empty()) {
      const std::size_t eq = xtion_fault.find('=');
      const std::string name = xtion_fault.substr(0, eq);
      if (eq == std::string::npos || (name != "unplug" && name != "malformed"))
        throw std::invalid_argument("--xtion-fault expects unplug=N or malformed=N, got '" + xtion_fault + "'");
      const unsigned long long n = std::stoull(xtion_fault.substr(eq + 1));
      if (n == 0) throw std::invalid_argument("--xtion-fault " + name + ": N must be at least 1");
      (name == "unplug" ? a.xtion_unplug_after : a.xtion_malformed_every) = n;
    }
    if (!a.hokuyo.empty() && a.hokuyo.rfind("tcp:", 0) != 0 && a.hokuyo.rfind("pty:", 0) != 0)
      throw std::invalid_argument("--hokuyo expects tcp:HOST:PORT or pty:PATH, got '" + a.hokuyo + "'");
    if (!a.xtion_socket.empty() && a.speed == 0.0)
      throw std::invalid_argument("--xtion-socket needs a pace: a camera cannot run as fast as possible (--speed > 0)");
    if (!a.hokuyo.empty() && a.speed == 0.0)
      throw std::invalid_argument("--hokuyo needs a pace: a sensor cannot sweep as fast as possible (--speed > 0)");
    if (position->count() > 0) {
      a.position_port = position_port;
    } else {
      a.position_port = a.data_port + kPositionPortOffset;
      if (a.position_port > 65535)
        throw std::invalid_argument("PORT + 5940 is not a port; give --position-port explicitly");
    }
    // Now, while `app` and its options (which BagTopicOptions asks) still exist.
    a.bag_topics = a.topics.topics();
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl replay: %s\nRun with --help for more information.\n", e.what());
    return 2;
  }
  return std::nullopt;
}

std::string recording_file(const std::string& input) {
  struct stat st{};
  if (::stat(input.c_str(), &st) != 0) throw std::runtime_error(input + ": " + std::strerror(errno));
  return S_ISDIR(st.st_mode) ? input + "/vlp16.pcap" : input;
}

// An unconnected IPv4 UDP socket and the resolved destination address (port filled per datagram).
struct Destination {
  int fd = -1;
  sockaddr_storage address{};
  socklen_t address_size = 0;
  ~Destination() {
    if (fd >= 0) ::close(fd);
  }
};

void open_destination(const std::string& host, Destination& d) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found); rc != 0)
    throw std::runtime_error("cannot resolve '" + host + "': " + ::gai_strerror(rc));
  std::memcpy(&d.address, found->ai_addr, found->ai_addrlen);
  d.address_size = found->ai_addrlen;
  ::freeaddrinfo(found);
  d.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (d.fd < 0) throw std::runtime_error(std::string("cannot open a UDP socket: ") + std::strerror(errno));
}

// The recorded scans of DIR/hokuyo.scip, one per sweep, as the simulated sensor's source: each
// recorded scan reply is decoded and served again with its own timestamp. After the last one the
// sensor sees nothing (every step "no object"), its clock running on.
class RecordedScanSource final : public sim::ScanSource {
 public:
  explicit RecordedScanSource(const std::string& path) : reader_(path) {}
  void next_scan(sim::SourceScan& out) override {
    while (ready_.empty() && !done_) {
      TimeNs host_ns = 0;
      if (!reader_.next(host_ns, chunk_)) {
        done_ = true;
        if (!reader_.error().empty()) std::fprintf(stderr, "motl replay: %s\n", reader_.error().c_str());
        break;
      }
      std::string_view bytes(chunk_);
      while (parser_.parse(bytes, reply_)) {
        if (reply_.kind != scip::ReplyKind::kScan || reply_.scan.distance_mm.size() != kSteps) continue;
        sim::SourceScan scan;
        scan.timestamp_ms = reply_.timestamp_ms;
        scan.distance_mm = reply_.scan.distance_mm;
        scan.intensity = reply_.scan.intensity;
        ready_.push_back(std::move(scan));
      }
    }
    if (!ready_.empty()) {
      out = std::move(ready_.front());
      ready_.pop_front();
      last_ms_ = out.timestamp_ms;
      ++served_;
      return;
    }
    last_ms_ = (last_ms_ + 25) % static_cast<std::uint32_t>(scip::kTimestampModulusMs);
    out.timestamp_ms = last_ms_;
    out.distance_mm.assign(kSteps, 1);  // UTM-30LX error code 1: no object in range
    out.intensity.clear();
  }
  std::uint64_t served() const { return served_; }

 private:
  static constexpr std::size_t kSteps = scip::utm30lx::kLastStep - scip::utm30lx::kFirstStep + 1;
  ScipRecordingReader reader_;
  scip::ReplyParser parser_;
  scip::Reply reply_;
  std::string chunk_;
  std::deque<sim::SourceScan> ready_;
  bool done_ = false;
  std::uint32_t last_ms_ = 0;
  std::uint64_t served_ = 0;
};

}  // namespace

int cmd_replay(int argc, char** argv) {
  ReplayArgs args;
  if (const std::optional<int> exit_code = parse(argc, argv, args)) return *exit_code;
  // A bag: its packets and odometry as a recording in a temporary directory, removed at the end.
  struct TemporaryDir {
    std::string path;
    ~TemporaryDir() {
      std::error_code ec;
      if (!path.empty()) std::filesystem::remove_all(path, ec);
    }
  } imported;
  if (!args.bag.empty()) {
    std::string pattern = (std::filesystem::temp_directory_path() / "motl-replay-bag-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error(std::string("mkdtemp: ") + std::strerror(errno));
    imported.path = pattern;
    const BagTopics& topics = args.bag_topics;
    const BagImport r = import_bag(args.bag, imported.path, topics, args.quiet);
    if (!args.quiet) std::fprintf(stderr, "motl replay: %s\n", describe(r, args.bag, topics, imported.path).c_str());
    args.input = imported.path;
  }

  PcapSourceOptions source_options;
  source_options.path = recording_file(args.input);
  PcapSource source(source_options);
  Destination destination;
  open_destination(args.host, destination);
  auto* address = reinterpret_cast<sockaddr_in*>(&destination.address);

  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  Clock::time_point next_progress = started + kProgressInterval;
  std::uint64_t data = 0, position = 0, other = 0, skipped = 0, failed = 0, odometry_sent = 0;
  std::vector<Odometry> odometry;
  if (args.odom_port != 0) {
    struct stat st{};
    const std::string dir = ::stat(args.input.c_str(), &st) == 0 && S_ISDIR(st.st_mode) ? args.input : std::string();
    if (dir.empty()) throw std::runtime_error("--odom-port needs a recording directory with odom.csv");
    odometry = read_odometry_csv(dir + "/odom.csv");
    if (odometry.empty()) throw std::runtime_error(dir + "/odom.csv: missing or empty");
  }
  // The Hokuyo, served from its own thread at the sensor's sweep pace / speed.
  std::unique_ptr<RecordedScanSource> scan_source;
  std::unique_ptr<sim::ScipServer> hokuyo;
  if (!args.hokuyo.empty()) {
    struct stat st{};
    const bool is_dir = ::stat(args.input.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
    const std::string scip_file = args.input + "/hokuyo.scip";
    if (!is_dir || ::stat(scip_file.c_str(), &st) != 0)
      throw std::runtime_error("--hokuyo needs a recording directory with hokuyo.scip");
    scan_source = std::make_unique<RecordedScanSource>(scip_file);
    sim::ScipServerOptions server;
    server.address = args.hokuyo;
    server.sweep_period_ns = static_cast<TimeNs>(static_cast<double>(scip::utm30lx::kScanPeriodNs) / args.speed);
    hokuyo = std::make_unique<sim::ScipServer>(*scan_source, server);
    if (!args.quiet) {
      if (hokuyo->port() != 0)
        std::fprintf(stderr, "motl replay: Hokuyo UTM-30LX on tcp port %u\n", static_cast<unsigned>(hokuyo->port()));
      else
        std::fprintf(stderr, "motl replay: Hokuyo UTM-30LX on %s\n", hokuyo->device_path().c_str());
    }
    hokuyo->start();
  }
  // The Xtion, served from its own thread at the recorded receive times / speed, on the pcap's
  // timeline (its first record is the replay's start).
  std::unique_ptr<RecordedDepth> depth;
  std::unique_ptr<XtionFeed> xtion;
  if (!args.xtion_socket.empty()) {
    if (!RecordedDepth::exists(args.input))
      throw std::runtime_error("--xtion-socket needs a recording directory with xtion.oni and xtion_frames.csv");
    depth = std::make_unique<RecordedDepth>(args.input);
    PcapSource first(source_options);
    Datagram d{};
    const TimeNs zero_ns = first.read(d, std::chrono::milliseconds(0)) == ReadResult::kDatagram ? d.host_stamp_ns : 0;
    XtionFeedOptions feed;
    feed.socket_path = args.xtion_socket;
    feed.server.hello.width_px = static_cast<std::uint32_t>(depth->width());
    feed.server.hello.height_px = static_cast<std::uint32_t>(depth->height());
    feed.server.hello.fps = static_cast<std::uint32_t>(depth->fps());
    feed.server.hello.serial = "MOTL-REPLAY";
    feed.speed = args.speed;
    feed.timeline_zero_ns = zero_ns;
    feed.unplug_after_frames = args.xtion_unplug_after;
    feed.malformed_every_frames = args.xtion_malformed_every;
    xtion = std::make_unique<XtionFeed>(feed, [d = depth.get()](XtionFeedFrame& out) {
      if (!d->next(out.image)) return false;
      out.device_timestamp_us = d->device_timestamp_us();
      out.receive_ns = d->receive_ns();
      return true;
    });
    if (!args.quiet) std::fprintf(stderr, "motl replay: Xtion PRO LIVE as OpenNI2 device %s\n", xtion->uri().c_str());
    xtion->start(started);
  }
  std::size_t next_odometry = 0;
  std::uint32_t odometry_sequence = 0;
  std::optional<TimeNs> odometry_shift_ns;  // realtime at the first send - its recording time
  // Odometry recorded up to `until_ns` goes out before the datagram of that time.
  auto send_odometry_until = [&](TimeNs until_ns) {
    for (; next_odometry < odometry.size() && odometry[next_odometry].stamp_ns <= until_ns; ++next_odometry) {
      Odometry o = odometry[next_odometry];
      // On the recording's own timeline, moved to the replay's start: the timeline motld puts the
      // sensors' data on (their clocks are mapped with a bounded slew, README "Time"), so at any
      // --speed the poses line up with the scans they were recorded with. At --speed 1 this is the
      // time of sending.
      if (!odometry_shift_ns) {
        timespec now{};
        clock_gettime(CLOCK_REALTIME, &now);
        odometry_shift_ns = static_cast<TimeNs>(now.tv_sec) * kNsPerS + now.tv_nsec - until_ns;
      }
      o.stamp_ns += *odometry_shift_ns;
      const auto bytes = odometry::encode(o, odometry_sequence++);
      address->sin_port = htons(static_cast<std::uint16_t>(args.odom_port));
      if (::sendto(destination.fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&destination.address),
                   destination.address_size) == static_cast<ssize_t>(bytes.size())) {
        ++odometry_sent;
      } else {
        ++failed;
      }
    }
  };
  // Pace: each record is due at anchor_at + (its stamp - anchor_ns) / speed. A jump of the
  // recording's clock beyond --max-gap (a bad first stamp would otherwise mean a wait of decades)
  // moves the anchor to the record after it, which goes out at once.
  const TimeNs max_gap_ns = args.max_gap_s < 9e9 ? static_cast<TimeNs>(args.max_gap_s * 1e9)
                                                  : std::numeric_limits<TimeNs>::max();
  TimeNs anchor_ns = 0, previous_ns = 0;
  TimeNs played_ns = 0;  // recording time replayed before the anchor
  Clock::time_point anchor_at = started;
  std::uint64_t records = 0;
  Datagram datagram{};
  while (source.read(datagram, std::chrono::milliseconds(0)) == ReadResult::kDatagram) {
    const TimeNs stamp_ns = datagram.host_stamp_ns;
    if (records++ == 0) {
      anchor_ns = previous_ns = stamp_ns;
    } else if (stamp_ns - previous_ns > max_gap_ns || previous_ns - stamp_ns > max_gap_ns) {
      std::fprintf(stderr, "motl replay: skipped a gap of %.3f s in the recording's time before record %llu "
                   "(longer than --max-gap %g s)\n",
                   static_cast<double>(stamp_ns - previous_ns) / 1e9, static_cast<unsigned long long>(records),
                   args.max_gap_s);
      played_ns += previous_ns - anchor_ns;
      anchor_ns = stamp_ns;
      anchor_at = Clock::now();
    }
    previous_ns = stamp_ns;
    if (args.speed > 0.0) {
      const double offset_ns = static_cast<double>(stamp_ns - anchor_ns) / args.speed;
      std::this_thread::sleep_until(anchor_at + std::chrono::nanoseconds(static_cast<std::int64_t>(offset_ns)));
    }
    send_odometry_until(datagram.host_stamp_ns);
    int port = 0;
    std::uint64_t* counter = &other;
    if (datagram.dst_port == vlp16::kDefaultDataPort) {
      port = args.data_port;
      counter = &data;
    } else if (datagram.dst_port == vlp16::kDefaultPositionPort) {
      port = args.position_port;
      counter = &position;
    } else {
      port = args.data_port + (static_cast<int>(datagram.dst_port) - vlp16::kDefaultDataPort);
    }
    if (port < 1 || port > 65535) {
      ++skipped;
      continue;
    }
    address->sin_port = htons(static_cast<std::uint16_t>(port));
    const ssize_t sent = ::sendto(destination.fd, datagram.bytes.data(), datagram.size, 0,
                                  reinterpret_cast<const sockaddr*>(&destination.address), destination.address_size);
    if (sent == static_cast<ssize_t>(datagram.size)) {
      ++*counter;
    } else if (failed++ == 0) {
      std::fprintf(stderr, "motl replay: send to %s:%d failed: %s\n", args.host.c_str(), port, std::strerror(errno));
    }
    if (!args.quiet && Clock::now() >= next_progress) {
      next_progress += kProgressInterval;
      std::fprintf(stderr, "motl replay: %llu datagrams sent, recording time %.1f s\n",
                   static_cast<unsigned long long>(data + position + other),
                   static_cast<double>(played_ns + stamp_ns - anchor_ns) / 1e9);
    }
  }
  const SourceStats stats = source.stats();
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - started).count();
  if (xtion) {
    xtion->stop();
    const sim::XtionServerCounters c = xtion->counters();
    std::printf("served %llu recorded Xtion frames (%llu sent, %llu dropped, %llu without a client)\n",
                static_cast<unsigned long long>(xtion->frames_read()), static_cast<unsigned long long>(c.frames_sent),
                static_cast<unsigned long long>(c.frames_dropped), static_cast<unsigned long long>(c.frames_no_client));
  }
  if (hokuyo) {
    const sim::ScipServerCounters c = hokuyo->counters();
    hokuyo->stop();
    std::printf("served %llu recorded Hokuyo scans (%llu scan replies sent)\n",
                static_cast<unsigned long long>(scan_source->served()),
                static_cast<unsigned long long>(c.responder.scans_sent));
  }
  std::printf("sent %llu datagrams (data %llu, position %llu, other %llu, odometry %llu) in %.2f s\n",
              static_cast<unsigned long long>(data + position + other), static_cast<unsigned long long>(data),
              static_cast<unsigned long long>(position), static_cast<unsigned long long>(other),
              static_cast<unsigned long long>(odometry_sent), elapsed_s);
  if (skipped + failed + stats.truncated + stats.malformed > 0)
    std::fprintf(stderr,
                 "motl replay: not sent: %llu failed, %llu without a port mapping; %llu truncated and %llu malformed "
                 "records in the pcap\n",
                 static_cast<unsigned long long>(failed), static_cast<unsigned long long>(skipped),
                 static_cast<unsigned long long>(stats.truncated), static_cast<unsigned long long>(stats.malformed));
  if (!stats.error.empty()) {
    std::fprintf(stderr, "motl replay: %s: %s\n", source_options.path.c_str(), stats.error.c_str());
    return 1;
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace motl::tools
