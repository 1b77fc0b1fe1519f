// `motl sim`: render a scene into a recording directory and/or live UDP datagrams.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <utility>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <time.h>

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

constexpr const char* kUsage = R"(usage: motl sim --scene FILE [--out DIR] [--live HOST:PORT] [options]

Renders a scene (config/scenes/*.yaml) as a VLP-16 would see it from the robot, and writes a
recording directory (vlp16.pcap, vlp16_hits.bin, truth.jsonl, odom.csv, manifest.yaml, scene.yaml,
hokuyo.scip, hokuyo_hits.bin when the scene's Hokuyo UTM-30LX is enabled, and xtion.oni,
xtion_frames.csv with --xtion) and/or sends the datagrams live (VLP-16 data and position packets,
and 50 Hz odometry datagrams). The same scene, seed and options give the same bytes.

  --scene FILE          scene file (required)
  --seed N              seed for people, bodies and sensor noise (default 1)
  --duration SECONDS    simulated time to render (default 60)
  --out DIR             write a recording directory
  --live HOST:PORT      send data packets to HOST:PORT at real-time pace
  --position-port PORT  position packets' port in live mode (default 8308)
  --odom-port PORT      odometry datagrams' port in live mode (default 2370; 0 = none)
  --hokuyo ADDRESS      also serve the scene's Hokuyo UTM-30LX over SCIP 2.0 while rendering
                        live: tcp:HOST:PORT (as a UTM-30LX-EW) or pty:PATH (a pseudo-terminal
                        whose slave is linked at PATH, as the UTM-30LX's /dev/ttyACM0)
  --hokuyo-fault F=N    inject a sensor fault (repeatable): garble=N or bad-sum=N (every Nth
                        scan), stall=N (after N scans, 2 s without data), disconnect=N,
                        malfunction=N (after N scans)
  --xtion               also render the scene's ASUS Xtion PRO LIVE (depth 640x480 at 30 Hz):
                        recorded into xtion.oni with OpenNI2's recorder (through MOTL's
                        OpenNI2 driver plugin) and, live, served to that plugin (--xtion-socket)
  --xtion-socket PATH   live: serve the depth frames on this socket; OpenNI2 lists the camera as
                        motl-sim://xtionPATH (motld: xtion.uri)
  --xtion-fault F=N     live camera fault (repeatable): unplug=N (after N frames the camera is
                        gone for 2 s), malformed=N (every Nth frame one the driver must refuse)
  --speed X             live pace: X times real time (default 1; 0 = as fast as possible)
  --start UTC           sensor time at the start, e.g. 2026-01-01T12:00:00Z (the default)
  --rpm RPM             override the scene's rotation speed (300..1200)
  --quiet               no progress on stderr
  -h, --help            this text
)";

constexpr const char* kDefaultStart = sim::kDefaultStartUtc;

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr, "motl sim: %s\n(run 'motl sim --help' for usage)\n", message.c_str());
  std::exit(2);
}

double parse_number(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream os;
    os << flag << ": expected a number in [" << lo << ", " << hi << "], got '" << text << "'";
    usage_error(os.str());
  }
  return v;
}

struct Args {
  std::string scene;
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  std::string out;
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

// "garble=40" and the like (--hokuyo-fault).
void parse_fault(const std::string& text, sim::ScipFaults& f) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) usage_error("--hokuyo-fault: expected NAME=N, got '" + text + "'");
  const std::string name = text.substr(0, eq);
  const auto n = static_cast<std::uint32_t>(parse_number("--hokuyo-fault " + name, text.substr(eq + 1), 1, 1e9));
  if (name == "garble") {
    f.garble_every_scans = n;
  } else if (name == "bad-sum") {
    f.bad_sum_every_scans = n;
  } else if (name == "stall") {
    f.stall_after_scans = n;
    f.stall_ns = 2 * kNsPerS;
  } else if (name == "disconnect") {
    f.disconnect_after_scans = n;
  } else if (name == "malfunction") {
    f.malfunction_after_scans = n;
  } else {
    usage_error("--hokuyo-fault: unknown fault '" + name + "' (garble, bad-sum, stall, disconnect, malfunction)");
  }
}

Args parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (flag == "--quiet") {
      a.quiet = true;
      continue;
    }
    if (flag == "--xtion") {
      a.xtion = true;
      continue;
    }
    if (i + 1 >= argc) usage_error(flag + ": missing value");
    const std::string value = argv[++i];
    if (flag == "--scene") {
      a.scene = value;
    } else if (flag == "--seed") {
      char* end = nullptr;
      a.seed = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || value[0] == '-') usage_error("--seed: expected a non-negative integer");
    } else if (flag == "--duration") {
      a.duration_s = parse_number(flag, value, 0.001, 1e6);
    } else if (flag == "--out") {
      a.out = value;
    } else if (flag == "--live") {
      const std::size_t colon = value.rfind(':');
      if (colon == std::string::npos || colon == 0) usage_error("--live: expected HOST:PORT");
      a.live_host = value.substr(0, colon);
      a.live_port = static_cast<std::uint16_t>(parse_number(flag, value.substr(colon + 1), 1, 65535));
    } else if (flag == "--position-port") {
      a.position_port = static_cast<std::uint16_t>(parse_number(flag, value, 1, 65535));
    } else if (flag == "--odom-port") {
      a.odom_port = static_cast<std::uint16_t>(parse_number(flag, value, 0, 65535));
    } else if (flag == "--speed") {
      a.speed = parse_number(flag, value, 0.0, 1000.0);
    } else if (flag == "--start") {
      a.start = value;
    } else if (flag == "--rpm") {
      a.rpm = parse_number(flag, value, 300.0, 1200.0);
    } else if (flag == "--hokuyo") {
      if (value.rfind("tcp:", 0) != 0 && value.rfind("pty:", 0) != 0)
        usage_error("--hokuyo: expected tcp:HOST:PORT or pty:PATH, got '" + value + "'");
      a.hokuyo = value;
    } else if (flag == "--hokuyo-fault") {
      parse_fault(value, a.hokuyo_faults);
    } else if (flag == "--xtion-socket") {
      a.xtion_socket = value;
      a.xtion = true;
    } else if (flag == "--xtion-fault") {
      const std::size_t eq = value.find('=');
      const std::string name = value.substr(0, eq);
      if (eq == std::string::npos || (name != "unplug" && name != "malformed"))
        usage_error("--xtion-fault: expected unplug=N or malformed=N, got '" + value + "'");
      const auto n = static_cast<std::uint64_t>(parse_number("--xtion-fault " + name, value.substr(eq + 1), 1, 1e9));
      (name == "unplug" ? a.xtion_unplug_after : a.xtion_malformed_every) = n;
    } else {
      usage_error("unknown option '" + flag + "'");
    }
  }
  if (a.scene.empty()) usage_error("--scene is required");
  if (a.out.empty() && a.live_host.empty()) usage_error("nothing to do: give --out DIR and/or --live HOST:PORT");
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
  std::unique_ptr<sim::RecordingWriter> writer;
  if (!args.out.empty()) {
    writer = std::make_unique<sim::RecordingWriter>(
        args.out, world, renderer,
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
  std::uint64_t next_report = 0;
  for (std::uint64_t i = 0; i < total; ++i) {
    renderer.render(packet);
    if (writer) writer->add(packet);
    if (sender) {
      if (i == 0) first_send_ns = packet.send_ns;
      if (args.speed > 0.0) {
        const auto due = wall_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                          static_cast<double>(packet.send_ns - first_send_ns) / args.speed));
        std::this_thread::sleep_until(due);
      }
      // Odometry up to this packet's time goes first: a receiver then always has the pose. Live
      // datagrams are stamped with this host's clock at sending, as a robot base on the robot PC
      // stamps them: the clock motld maps the VLP-16's time onto (recordings keep sensor time).
      while (odom_sim && odom_sim->next_stamp_ns() <= packet.stamp_ns) {
        Odometry odometry = odom_sim->next();
        timespec now{};
        clock_gettime(CLOCK_REALTIME, &now);
        odometry.stamp_ns = static_cast<TimeNs>(now.tv_sec) * kNsPerS + now.tv_nsec;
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
