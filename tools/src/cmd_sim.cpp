// `motl sim`: render a scene into a recording directory and/or live UDP datagrams.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <utility>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <time.h>

#include <CLI/CLI.hpp>

#include "bag_recording.hpp"
#include "commands.hpp"
#include "motl/drivers/odometry_codec.hpp"
#include "motl/sim/odometry_sim.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/scip_server.hpp"
#include "motl/sim/scip_transport.hpp"
#include "motl/sim/udp_sender.hpp"
#include "motl/sim/utm30lx_renderer.hpp"
#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/world.hpp"
#include "motl/sim/xtion_oni_writer.hpp"
#include "motl/sim/xtion_renderer.hpp"
#include "motl/sim/xtion_server.hpp"
#include "xtion_feed.hpp"

namespace motl::tools {
namespace {

constexpr const char* kDescription =
    "Renders a scene (config/scenes/*.yaml) as a VLP-16 would see it from the robot, and writes a recording\n"
    "directory (vlp16.pcap, vlp16_hits.bin, truth.jsonl, odom.csv, manifest.yaml, scene.yaml, hokuyo.scip and\n"
    "hokuyo_hits.bin when the scene's Hokuyo UTM-30LX is enabled, xtion.oni and xtion_frames.csv with --xtion),\n"
    "and/or the same world as a ROS1 bag (--bag), and/or sends the datagrams live (VLP-16 data and position\n"
    "packets, and 50 Hz odometry datagrams). The same scene, seed and options give the same bytes.";

constexpr const char* kDefaultStart = sim::kDefaultStartUtc;

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr, "motl sim: %s\n(run 'motl sim --help' for usage)\n", message.c_str());
  std::exit(2);
}

struct Args {
  std::string scene;
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  std::string out;
  std::string bag;
  std::string bag_compression = "none";
  std::string live_host;
  std::uint16_t live_port = 0;
  std::uint16_t position_port = vlp16::kDefaultPositionPort;
  std::uint16_t odom_port = odometry::kDefaultPort;
  double speed = 1.0;
  std::string start = kDefaultStart;
  std::optional<double> rpm;
  std::string hokuyo;        // empty: no SCIP server
  sim::ScipFaults hokuyo_faults;
  bool xtion = false;
  std::string xtion_socket;   // empty: no live camera
  std::uint64_t xtion_unplug_after = 0;     // frames; 0 = never
  std::uint64_t xtion_malformed_every = 0;  // frames; 0 = never
  bool quiet = false;
};

// "garble=40" and the like (--hokuyo-fault); an error message, or empty.
std::string parse_fault(const std::string& text, sim::ScipFaults& f) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) return "expected NAME=N, got '" + text + "'";
  const std::string name = text.substr(0, eq);
  char* end = nullptr;
  const unsigned long long n = std::strtoull(text.c_str() + eq + 1, &end, 10);
  if (eq + 1 == text.size() || *end != '\0' || n < 1 || n > 1000000000ULL) return "expected NAME=N with N >= 1, got '" + text + "'";
  const auto v = static_cast<std::uint32_t>(n);
  if (name == "garble") {
    f.garble_every_scans = v;
  } else if (name == "bad-sum") {
    f.bad_sum_every_scans = v;
  } else if (name == "stall") {
    f.stall_after_scans = v;
    f.stall_ns = 2 * kNsPerS;
  } else if (name == "disconnect") {
    f.disconnect_after_scans = v;
  } else if (name == "malfunction") {
    f.malfunction_after_scans = v;
  } else {
    return "unknown fault '" + name + "' (garble, bad-sum, stall, disconnect, malfunction)";
  }
  return {};
}

// Exits with the usage error (2) or --help (0) as the tool always has.
Args parse_args(int argc, char** argv) {
  Args a;
  CLI::App app(kDescription, "motl sim");
  std::string live;
  std::vector<std::string> hokuyo_faults, xtion_faults;
  app.add_option("--scene", a.scene, "scene file")->required();
  app.add_option("--seed", a.seed, "seed for people, bodies and sensor noise")->capture_default_str();
  app.add_option("--duration", a.duration_s, "simulated time to render (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--out", a.out, "write a recording directory");
  app.add_option("--bag", a.bag, "write the same world as a ROS1 bag (the topics of `motl bag export`; through a "
                                 "recording in a temporary directory when there is no --out)");
  app.add_option("--bag-compression", a.bag_compression, "the bag's chunks: none, lz4, bz2")
      ->check(CLI::IsMember({"none", "lz4", "bz2"}))
      ->capture_default_str();
  app.add_option("--live", live, "send data packets to HOST:PORT at real-time pace")->type_name("HOST:PORT");
  app.add_option("--position-port", a.position_port, "position packets' port in live mode")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  app.add_option("--odom-port", a.odom_port, "odometry datagrams' port in live mode (0 = none)")->capture_default_str();
  app.add_option("--hokuyo", a.hokuyo,
                 "also serve the scene's Hokuyo UTM-30LX over SCIP 2.0 while rendering live: tcp:HOST:PORT (as a "
                 "UTM-30LX-EW) or pty:PATH (a pseudo-terminal whose slave is linked at PATH, as the UTM-30LX's "
                 "/dev/ttyACM0)")
      ->type_name("ADDRESS");
  app.add_option("--hokuyo-fault", hokuyo_faults,
                 "inject a sensor fault (repeatable): garble=N or bad-sum=N (every Nth scan), stall=N (after N "
                 "scans, 2 s without data), disconnect=N, malfunction=N (after N scans)")
      ->type_name("F=N");
  app.add_flag("--xtion", a.xtion,
               "also render the scene's ASUS Xtion PRO LIVE (depth 640x480 at 30 Hz): recorded into xtion.oni with "
               "OpenNI2's recorder (through MOTL's OpenNI2 driver plugin) and, live, served to that plugin "
               "(--xtion-socket)");
  app.add_option("--xtion-socket", a.xtion_socket,
                 "live: serve the depth frames on this socket; OpenNI2 lists the camera as motl-sim://xtionPATH "
                 "(motld: xtion.uri)");
  app.add_option("--xtion-fault", xtion_faults,
                 "live camera fault (repeatable): unplug=N (after N frames the camera is gone for 2 s), malformed=N "
                 "(every Nth frame one the driver must refuse)")
      ->type_name("F=N");
  app.add_option("--speed", a.speed, "live pace: X times real time (0 = as fast as possible)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--start", a.start, "sensor time at the start (UTC)")->capture_default_str();
  app.add_option("--rpm", a.rpm, "override the scene's rotation speed (300..1200)")->check(CLI::Range(300.0, 1200.0));
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::exit(app.exit(e));
  } catch (const CLI::ParseError& e) {
    usage_error(e.what());
  }
  if (!live.empty()) {
    const std::size_t colon = live.rfind(':');
    char* end = nullptr;
    const unsigned long port = colon == std::string::npos ? 0 : std::strtoul(live.c_str() + colon + 1, &end, 10);
    if (colon == std::string::npos || colon == 0 || *end != '\0' || port < 1 || port > 65535)
      usage_error("--live: expected HOST:PORT, got '" + live + "'");
    a.live_host = live.substr(0, colon);
    a.live_port = static_cast<std::uint16_t>(port);
  }
  for (const std::string& f : hokuyo_faults) {
    const std::string error = parse_fault(f, a.hokuyo_faults);
    if (!error.empty()) usage_error("--hokuyo-fault: " + error);
  }
  for (const std::string& value : xtion_faults) {
    const std::size_t eq = value.find('=');
    const std::string name = value.substr(0, eq);
    char* end = nullptr;
    const unsigned long long n = eq == std::string::npos ? 0 : std::strtoull(value.c_str() + eq + 1, &end, 10);
    if (eq == std::string::npos || (name != "unplug" && name != "malformed") || *end != '\0' || n < 1)
      usage_error("--xtion-fault: expected unplug=N or malformed=N, got '" + value + "'");
    (name == "unplug" ? a.xtion_unplug_after : a.xtion_malformed_every) = n;
  }
  if (!a.xtion_socket.empty()) a.xtion = true;
  if (!a.hokuyo.empty() && a.hokuyo.rfind("tcp:", 0) != 0 && a.hokuyo.rfind("pty:", 0) != 0)
    usage_error("--hokuyo: expected tcp:HOST:PORT or pty:PATH, got '" + a.hokuyo + "'");
  if (a.out.empty() && a.bag.empty() && a.live_host.empty())
    usage_error("nothing to do: give --out DIR, --bag FILE and/or --live HOST:PORT");
  if (!a.hokuyo.empty() && a.live_host.empty()) usage_error("--hokuyo serves scans live: it needs --live HOST:PORT");
  if (!a.hokuyo.empty() && a.speed == 0.0) usage_error("--hokuyo needs a live pace (--speed > 0)");
  if (!a.xtion_socket.empty() && a.live_host.empty()) usage_error("--xtion-socket serves frames live: it needs --live HOST:PORT");
  if (!a.xtion_socket.empty() && a.speed == 0.0) usage_error("--xtion-socket needs a live pace (--speed > 0)");
  return a;
}

// xtion.oni through OpenNI2's recorder (RecordingWriter's depth sink).
class OniSink final : public sim::DepthFrameSink {
 public:
  OniSink(const std::string& path, const sim::XtionSpec& spec) : writer_(path, options(spec)) {}
  void write(const DepthImage& image, std::uint64_t device_timestamp_us) override {
    writer_.write(image, device_timestamp_us);
  }
  void close() override { writer_.close(); }

 private:
  static sim::OniWriterOptions options(const sim::XtionSpec& spec) {
    sim::OniWriterOptions o;
    o.width = spec.width;
    o.height = spec.height;
    o.fps = spec.fps;
    o.hfov_rad = static_cast<float>(spec.hfov_rad);
    o.vfov_rad = static_cast<float>(spec.vfov_rad);
    return o;
  }
  sim::OniWriter writer_;
};

}  // namespace

int cmd_sim(int argc, char** argv) {
  const Args args = parse_args(argc, argv);
  TimeNs start_ns = 0;
  if (!sim::parse_utc(args.start, start_ns)) usage_error("--start: expected UTC like " + std::string(kDefaultStart));

  std::ifstream in(args.scene, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "motl sim: %s: cannot open scene file\n", args.scene.c_str());
    return 1;
  }
  std::ostringstream text;
  text << in.rdbuf();
  sim::Scene scene;
  try {
    scene = sim::parse_scene(text.str(), args.scene);
  } catch (const sim::SceneError& e) {
    std::fprintf(stderr, "motl sim: %s\n", e.what());
    return 1;
  }
  if (args.rpm) scene.vlp16.rpm = *args.rpm;
  if (args.xtion) scene.xtion.enabled = true;

  // People are planned a minute beyond the end so that nobody vanishes at the last packet.
  const sim::World world(scene, args.seed, args.duration_s + 60.0);
  sim::Vlp16Renderer renderer(world, scene.vlp16, start_ns, args.seed);
  // --bag without --out: the recording goes to a temporary directory, exported, then removed.
  struct TemporaryDir {
    std::string path;
    ~TemporaryDir() {
      std::error_code ec;
      if (!path.empty()) std::filesystem::remove_all(path, ec);
    }
  } temporary;
  std::string out_dir = args.out;
  if (out_dir.empty() && !args.bag.empty()) {
    std::string pattern = (std::filesystem::temp_directory_path() / "motl-sim-bag-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      std::fprintf(stderr, "motl sim: cannot create a temporary directory for --bag\n");
      return 1;
    }
    out_dir = temporary.path = pattern;
  }
  std::unique_ptr<sim::RecordingWriter> writer;
  if (!out_dir.empty()) {
    writer = std::make_unique<sim::RecordingWriter>(
        out_dir, world, renderer,
        sim::RecordingInfo{args.scene, text.str(), args.seed, args.duration_s, start_ns},
        [](const std::string& path, const sim::XtionSpec& spec) { return std::make_unique<OniSink>(path, spec); });
  }
  std::unique_ptr<sim::UdpSender> sender;
  std::unique_ptr<sim::UdpSender> odom_sender;
  std::unique_ptr<sim::OdometrySimulator> odom_sim;
  std::uint32_t odom_sequence = 0;
  if (!args.live_host.empty()) {
    sender = std::make_unique<sim::UdpSender>(args.live_host, args.live_port, args.position_port);
    if (args.odom_port != 0) {
      odom_sender = std::make_unique<sim::UdpSender>(args.live_host, args.odom_port, args.odom_port);
      odom_sim = std::make_unique<sim::OdometrySimulator>(world, start_ns, args.seed);
    }
  }

  // The Hokuyo: its own renderer of the same world, paced by the SCIP server's thread (a sweep
  // every 25 ms / speed), from the same sim time 0 as the VLP-16.
  std::unique_ptr<sim::Utm30lxRenderer> hokuyo_renderer;
  std::unique_ptr<sim::CallbackScanSource> hokuyo_source;
  std::unique_ptr<sim::ScipServer> hokuyo_server;
  if (!args.hokuyo.empty()) {
    if (!scene.hokuyo.enabled) {
      std::fprintf(stderr, "motl sim: --hokuyo: the scene's hokuyo is disabled (hokuyo.enabled: false)\n");
      return 1;
    }
    hokuyo_renderer = std::make_unique<sim::Utm30lxRenderer>(world, scene.hokuyo, start_ns, args.seed);
    hokuyo_source = std::make_unique<sim::CallbackScanSource>([r = hokuyo_renderer.get()](sim::SourceScan& out) {
      sim::RenderedScan scan;
      r->render(scan);
      out.timestamp_ms = scan.timestamp_ms;
      out.distance_mm = std::move(scan.distance_mm);
      out.intensity = std::move(scan.intensity);
    });
    sim::ScipServerOptions server;
    server.address = args.hokuyo;
    server.faults = args.hokuyo_faults;
    server.sweep_period_ns = static_cast<TimeNs>(static_cast<double>(scip::utm30lx::kScanPeriodNs) / args.speed);
    try {
      hokuyo_server = std::make_unique<sim::ScipServer>(*hokuyo_source, server);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "motl sim: --hokuyo %s: %s\n", args.hokuyo.c_str(), e.what());
      return 1;
    }
    if (!args.quiet) {
      if (hokuyo_server->port() != 0)
        std::fprintf(stderr, "motl sim: Hokuyo UTM-30LX on tcp port %u\n", static_cast<unsigned>(hokuyo_server->port()));
      else
        std::fprintf(stderr, "motl sim: Hokuyo UTM-30LX on %s\n", hokuyo_server->device_path().c_str());
    }
  }

  // The live camera: its own renderer of the same world, on the feed's thread.
  std::unique_ptr<sim::XtionRenderer> xtion_renderer;
  std::unique_ptr<XtionFeed> xtion;
  if (!args.xtion_socket.empty()) {
    xtion_renderer = std::make_unique<sim::XtionRenderer>(world, scene.xtion, start_ns, args.seed);
    XtionFeedOptions feed;
    feed.socket_path = args.xtion_socket;
    feed.server.hello.width_px = static_cast<std::uint32_t>(scene.xtion.width);
    feed.server.hello.height_px = static_cast<std::uint32_t>(scene.xtion.height);
    feed.server.hello.fps = static_cast<std::uint32_t>(scene.xtion.fps);
    feed.server.hello.hfov_rad = static_cast<float>(scene.xtion.hfov_rad);
    feed.server.hello.vfov_rad = static_cast<float>(scene.xtion.vfov_rad);
    feed.server.hello.serial = "MOTL-SIM-LIVE";
    feed.speed = args.speed;
    feed.timeline_zero_ns = start_ns;
    feed.unplug_after_frames = args.xtion_unplug_after;
    feed.malformed_every_frames = args.xtion_malformed_every;
    try {
      // One frame's buffers, reused: the renderer fills them, the image is swapped out to the feed
      // (whose previous buffer comes back to be rendered into), so 30 Hz allocates nothing.
      xtion = std::make_unique<XtionFeed>(feed, [r = xtion_renderer.get(),
                                                 frame = std::make_shared<sim::RenderedDepthFrame>()](XtionFeedFrame& out) {
        r->render(*frame);
        std::swap(out.image, frame->image);
        out.device_timestamp_us = frame->device_timestamp_us;
        out.receive_ns = frame->receive_ns;
        return true;
      });
    } catch (const std::exception& e) {
      std::fprintf(stderr, "motl sim: --xtion-socket %s: %s\n", args.xtion_socket.c_str(), e.what());
      return 1;
    }
    if (!args.quiet) std::fprintf(stderr, "motl sim: Xtion PRO LIVE as OpenNI2 device %s\n", xtion->uri().c_str());
  }

  const auto total = static_cast<std::uint64_t>(
      std::ceil(args.duration_s * 1e9 / static_cast<double>(renderer.packet_period_ns())));
  const auto wall_start = std::chrono::steady_clock::now();
  if (hokuyo_server) hokuyo_server->start();
  if (xtion) xtion->start(wall_start);
  sim::RenderedPacket packet;
  TimeNs first_send_ns = 0;
  TimeNs realtime_at_first_send_ns = 0;
  std::uint64_t next_report = 0;
  for (std::uint64_t i = 0; i < total; ++i) {
    renderer.render(packet);
    if (writer) writer->add(packet);
    if (sender) {
      if (i == 0) {
        first_send_ns = packet.send_ns;
        timespec now{};
        clock_gettime(CLOCK_REALTIME, &now);
        realtime_at_first_send_ns = static_cast<TimeNs>(now.tv_sec) * kNsPerS + now.tv_nsec;
      }
      if (args.speed > 0.0) {
        const auto due = wall_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                          static_cast<double>(packet.send_ns - first_send_ns) / args.speed));
        std::this_thread::sleep_until(due);
      }
      // Odometry up to this packet's time goes first: a receiver then always has the pose. Live
      // datagrams are stamped with this host's clock, as a robot base on the robot PC stamps
      // them: the clock motld maps the VLP-16's time onto (recordings keep sensor time). The stamp
      // is the measurement's time on that clock: the first send's, plus the simulated time since,
      // which at --speed X runs X times as fast as the host's, as the VLP-16's data then do
      // (motld runs on data time; `motl replay` stamps odometry the same way).
      while (odom_sim && odom_sim->next_stamp_ns() <= packet.stamp_ns) {
        Odometry odometry = odom_sim->next();
        odometry.stamp_ns = realtime_at_first_send_ns + (odometry.stamp_ns - first_send_ns);
        const auto bytes = odometry::encode(odometry, odom_sequence++);
        odom_sender->send_data(bytes.data(), bytes.size());
      }
      sender->send_data(packet.bytes.data(), packet.bytes.size());
      if (packet.has_position) sender->send_position(packet.position_bytes.data(), packet.position_bytes.size());
    }
    if (!args.quiet && i >= next_report) {
      const double sim_s = renderer.sim_time_s(packet.stamp_ns);
      const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      std::fprintf(stderr, "motl sim: %6.1f / %.1f s simulated (%.1fx real time)\n", sim_s, args.duration_s,
                   wall_s > 0.0 ? sim_s / wall_s : 0.0);
      next_report += std::max<std::uint64_t>(1, total / 20);
    }
  }
  if (hokuyo_server) {
    const sim::ScipServerCounters c = hokuyo_server->counters();
    hokuyo_server->stop();
    if (!args.quiet)
      std::fprintf(stderr, "motl sim: Hokuyo served %llu scans to %llu connections\n",
                   static_cast<unsigned long long>(c.responder.scans_sent),
                   static_cast<unsigned long long>(c.connections + c.plugs));
  }
  if (xtion) {
    xtion->stop();
    const sim::XtionServerCounters c = xtion->counters();
    if (!args.quiet)
      std::fprintf(stderr, "motl sim: Xtion served %llu frames to %llu connections (%llu dropped, %llu without a client)\n",
                   static_cast<unsigned long long>(c.frames_sent), static_cast<unsigned long long>(c.connections),
                   static_cast<unsigned long long>(c.frames_dropped), static_cast<unsigned long long>(c.frames_no_client));
  }
  if (writer) {
    writer->finish();
    if (!args.quiet && writer->xtion_frames() > 0)
      std::fprintf(stderr, "motl sim: %llu Xtion frames recorded\n", static_cast<unsigned long long>(writer->xtion_frames()));
    if (!args.quiet && scene.hokuyo.enabled) {
      std::fprintf(stderr, "motl sim: %llu Hokuyo scans recorded\n",
                   static_cast<unsigned long long>(writer->hokuyo_scans()));
    }
  }
  if (!args.bag.empty()) {
    const BagTopics topics;
    const BagExport exported = export_recording(out_dir, args.bag, topics, compression_from_name(args.bag_compression),
                                                args.quiet);
    if (!args.quiet) std::fprintf(stderr, "motl sim: %s\n", describe(exported, out_dir, topics, args.bag).c_str());
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!args.quiet) {
    std::fprintf(stderr, "motl sim: %llu data packets, %.1f s simulated in %.1f s (%.1fx real time)%s\n",
                 static_cast<unsigned long long>(total), args.duration_s, wall_s,
                 wall_s > 0.0 ? args.duration_s / wall_s : 0.0,
                 (sender && sender->failures() > 0) || (odom_sender && odom_sender->failures() > 0) ? ", some datagrams could not be sent" : "");
  }
  return 0;
}

}  // namespace motl::tools
