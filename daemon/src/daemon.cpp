#include "motl/daemon/daemon.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <mutex>
#include <optional>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "motl/core/svm_model.hpp"
#include "motl/daemon/health.hpp"
#include "motl/daemon/metrics.hpp"
#include "motl/daemon/perception_pipeline.hpp"
#include "motl/daemon/sd_notify.hpp"
#include "motl/daemon/log_format.hpp"
#include "motl/daemon/status_report.hpp"
#include "motl/daemon/status_server.hpp"
#include "motl/daemon/vlp16_pipeline.hpp"
#include "motl/drivers/udp_source.hpp"

namespace motl::daemon {
namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kTick = std::chrono::milliseconds(100);
// A stage that has not iterated for this long is stuck: stop pinging the watchdog. Each loop
// iterates at least every read_timeout (200 ms), so this leaves a wide margin.
constexpr auto kStageDeadline = std::chrono::seconds(2);

void configure_logging(const LogConfig& config) {
  auto logger = spdlog::stderr_color_mt("motld");
  // journald stamps every line itself and takes its priority from the line; a terminal gets the time.
  logger->set_formatter(log_formatter(std::getenv("JOURNAL_STREAM") != nullptr));
  logger->set_level(spdlog::level::from_str(config.level));
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

bool write_ready_file(const std::string& path, const DaemonInfo& info) {
  const std::string temp = path + ".tmp";
  std::FILE* f = std::fopen(temp.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "pid=%ld\nstatus_port=%u\nvlp16_port=%u\nvlp16_position_port=%u\nodometry_port=%u\n",
               static_cast<long>(::getpid()), info.status_port, info.vlp16_port, info.vlp16_position_port,
               info.odometry_port);
  const bool ok = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  return std::fclose(f) == 0 && ok && std::rename(temp.c_str(), path.c_str()) == 0;
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

namespace {

// The learner keys a running learner takes (BatchLearner::set_options); the store's bounds, its
// queue and the training process's priority need a restart.
constexpr const char* kLiveLearnerKeys[] = {"batch_positives", "batch_negatives", "max_iterations",
                                            "halt_on_stability", "stability_min_growth", "pace_negatives",
                                            "pace_slack", "svm_c", "svm_gamma", "grid_search"};

bool live_key(const std::string& key) {
  if (key == "log.level" || key == "status.log_interval_s") return true;
  if (key.rfind("labels.", 0) == 0) return key != "labels.mode";
  if (key.rfind("output.", 0) == 0) return true;
  for (const char* k : kLiveLearnerKeys)
    if (key == std::string("learner.") + k) return true;
  return false;
}

}  // namespace

ReloadPlan plan_reload(const DaemonConfig& running, const DaemonConfig& loaded) {
  ReloadPlan plan;
  for (const std::string& key : changed_keys(running, loaded)) {
    if (live_key(key)) plan.applied.push_back(key);
    else plan.need_restart.push_back(key);
  }
  return plan;
}

DaemonConfig with_live_keys(const DaemonConfig& running, const DaemonConfig& loaded) {
  DaemonConfig next = running;
  next.log = loaded.log;
  next.status.log_interval_s = loaded.status.log_interval_s;
  next.labels = loaded.labels;
  next.labels.mode = running.labels.mode;
  next.output = loaded.output;
  LearnerConfig& l = next.learner;
  const LearnerConfig& n = loaded.learner;
  l.batch_positives = n.batch_positives;
  l.batch_negatives = n.batch_negatives;
  l.max_iterations = n.max_iterations;
  l.halt_on_stability = n.halt_on_stability;
  l.stability_min_growth = n.stability_min_growth;
  l.pace_negatives = n.pace_negatives;
  l.pace_slack = n.pace_slack;
  l.svm_c = n.svm_c;
  l.svm_gamma = n.svm_gamma;
  l.grid_search = n.grid_search;
  return next;
}

namespace {

std::string joined(const std::vector<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

int run_daemon(const DaemonConfig& config, const RunOptions& options) {
  configure_logging(config.log);
  const Clock::time_point started = Clock::now();

  // Before any thread exists, so every thread inherits the mask and only sigtimedwait below
  // ever sees these signals.
  const sigset_t signals = stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  spdlog::info("motld {} starting (pid {})", options.version, static_cast<long>(::getpid()));
  // libsvm's one global, its print hook, is set once before any thread trains: its chatter goes
  // to the debug log (libsvm's other global, setlocale in its model I/O, is never reached: MOTL
  // serialises models itself).
  init_libsvm([](const char* text) { spdlog::debug("libsvm: {}", text); });
  DaemonInfo info;
  info.version = options.version;
  std::atomic<double> revolution_rate_hz{0.0};
  // The health report, judged by the main loop, read by the status thread.
  std::mutex health_mutex;
  HealthReport health;

  // Module 1: the learning loop (detection, tracking, labelling, learner), the consumer of
  // module 2, so it starts first and stops last.
  LiveFeed feed;  // pipeline -> status server: the live view's frames; outlives both
  std::unique_ptr<PerceptionPipeline> perception;
  try {
    perception = std::make_unique<PerceptionPipeline>(config, config.state_dir);
    if (config.status.max_viewers > 0) perception->set_live_feed(&feed, config.status.view_points);
    perception->start();
    info.odometry_port = perception->odometry_port();
    const PerceptionSnapshot p = perception->snapshot();
    spdlog::info("learning: state {} model iteration {}{}{}", config.state_dir, p.model_iteration,
                 p.learner.model_source.empty() ? "" : " from " + p.learner.model_source,
                 info.odometry_port ? fmt::format(", odometry on port {}", info.odometry_port) : ", no odometry");
    if (!p.learner.last_error.empty()) spdlog::warn("learning: {}", p.learner.last_error);
  } catch (const std::exception& e) {
    spdlog::critical("learning: cannot start: {}", e.what());
    sd_notify(std::string("STATUS=failed: ") + e.what());
    return 1;
  }

  // Module 2: the VLP-16 receive path.
  std::unique_ptr<Vlp16Pipeline> vlp16;
  try {
    UdpSourceOptions udp;
    udp.bind_address = config.vlp16.bind_address;
    udp.ports = {config.vlp16.port};
    if (config.vlp16.position_port != 0) udp.ports.push_back(config.vlp16.position_port);
    udp.multicast_group = config.vlp16.multicast_group;
    udp.sender_filter = config.vlp16.sender;
    udp.rcvbuf_bytes = static_cast<int>(config.vlp16.rcvbuf_bytes);
    auto source = std::make_unique<UdpSource>(udp);
    const std::vector<std::uint16_t> bound = source->bound_ports();
    info.vlp16_port = bound.at(0);
    info.vlp16_position_port = bound.size() > 1 ? bound[1] : 0;
    const SourceStats stats = source->stats();
    spdlog::info("vlp16: listening on {} data port {} position port {} (SO_RCVBUF requested {} effective {})",
                 udp.bind_address, info.vlp16_port, info.vlp16_position_port, stats.rcvbuf_requested,
                 stats.rcvbuf_effective);
    if (stats.rcvbuf_effective < stats.rcvbuf_requested)
      spdlog::warn("vlp16: the kernel granted a smaller receive buffer than requested; raise net.core.rmem_max "
                   "(systemd/90-motl-udp.conf)");

    Vlp16PipelineOptions pipeline;
    pipeline.queue_capacity = config.vlp16.queue_capacity;
    pipeline.data_port = info.vlp16_port;
    pipeline.position_port = info.vlp16_position_port;
    pipeline.cut_azimuth_deg = config.vlp16.cut_azimuth_deg;
    PerceptionPipeline* sink = perception.get();
    pipeline.on_data_packet = [sink](TimeNs stamp_ns, TimeNs host_ns) { sink->on_data_packet(stamp_ns, host_ns); };
    vlp16 = std::make_unique<Vlp16Pipeline>(std::move(source), pipeline,
                                            [sink](Revolution&& r) { sink->on_revolution(std::move(r)); });
    vlp16->start();
  } catch (const std::exception& e) {
    spdlog::critical("vlp16: cannot start: {}", e.what());
    sd_notify(std::string("STATUS=failed: ") + e.what());
    perception->stop();
    return 1;
  }

  // Module 3: the status endpoint.
  std::unique_ptr<StatusServer> status;
  try {
    StatusServerOptions server;
    server.bind_address = config.status.bind_address;
    server.port = config.status.port;
    server.max_connections = config.status.max_connections;
    server.client_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(config.status.client_timeout_s * 1000.0));
    server.max_viewers = config.status.max_viewers;
    if (config.status.max_viewers > 0) server.feed = &feed;
    const Vlp16Pipeline* pipeline = vlp16.get();
    const PerceptionPipeline* learning = perception.get();
    const std::unique_ptr<StatusServer>* self = &status;
    // GET /metrics: the same snapshots in the Prometheus text format.
    const StatusServer::Handler metrics = [pipeline, learning, started, &health_mutex, &health] {
      HealthState state;
      {
        std::lock_guard<std::mutex> lock(health_mutex);
        state = health.state;
      }
      return metrics_text(pipeline->snapshot(), learning->snapshot(), state, seconds_between(started, Clock::now()));
    };
    StatusServer::Endpoints endpoints{{"/metrics", {std::string(kMetricsContentType), metrics}}};
    if (server.feed != nullptr) {  // the live view: its page, and /live (StatusServerOptions::feed)
      endpoints["/"] = view_page_endpoint();
      endpoints["/view/info"] = {"application/json", [] { return std::string("{\"offline\":false}"); }};
    }
    status = std::make_unique<StatusServer>(server, [pipeline, learning, &info, &revolution_rate_hz, started,
                                                     &health_mutex, &health, self] {
      std::string health_text;
      {
        std::lock_guard<std::mutex> lock(health_mutex);
        health_text = health_json(health);
      }
      // The handler runs on the server's own thread, so the server exists.
      const StatusServerStats server_stats = (*self)->stats();
      return status_json(info, seconds_between(started, Clock::now()), revolution_rate_hz.load(),
                         pipeline->snapshot(), perception_status_json(learning->snapshot()), health_text,
                         status_server_json(server_stats));
    }, endpoints);
    info.status_port = status->port();
    status->start();
    spdlog::info("status listening on {}:{}", config.status.bind_address, info.status_port);
  } catch (const std::exception& e) {
    spdlog::critical("status: cannot start: {}", e.what());
    sd_notify(std::string("STATUS=failed: ") + e.what());
    vlp16->stop();
    perception->stop();
    return 1;
  }

  if (options.ready_file && !write_ready_file(*options.ready_file, info))
    spdlog::warn("cannot write the ready file {}", *options.ready_file);
  sd_notify("READY=1\nSTATUS=running, waiting for the first statistics");
  spdlog::info("motld ready");

  const std::optional<std::chrono::microseconds> watchdog = sd_watchdog_period();
  auto tick = std::chrono::duration_cast<std::chrono::nanoseconds>(kTick);
  // sd_watchdog_enabled(3): ping every half of the period.
  const auto ping_interval = watchdog ? std::chrono::duration_cast<Clock::duration>(*watchdog / 2) : Clock::duration{};
  if (watchdog) tick = std::min(tick, std::chrono::duration_cast<std::chrono::nanoseconds>(ping_interval));
  Clock::time_point last_ping{};
  DaemonConfig running = config;  // what SIGHUP compares a reloaded file with
  auto log_interval = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config.status.log_interval_s));
  Vlp16Snapshot previous = vlp16->snapshot();
  Clock::time_point previous_at = started;
  std::vector<std::string> watchdog_stalled;  // the threads that stopped iterating, as last logged
  int stop_signal = 0;
  HealthMonitor monitor;
  HealthReport last_health;

  while (stop_signal == 0) {
    timespec timeout{};
    timeout.tv_sec = static_cast<std::time_t>(tick.count() / 1'000'000'000);
    timeout.tv_nsec = static_cast<long>(tick.count() % 1'000'000'000);
    const int received = sigtimedwait(&signals, nullptr, &timeout);
    if (received == SIGINT || received == SIGTERM) {
      stop_signal = received;
    } else if (received == SIGHUP) {
      // Reload: an invalid file changes nothing; a valid one applies what can change live and
      // names what needs a restart. systemd is told (sd_notify(3): RELOADING=1, then READY=1).
      sd_notify("RELOADING=1");
      try {
        const DaemonConfig loaded = load_config(options.config_file, options.overrides);
        const ReloadPlan plan = plan_reload(running, loaded);
        if (plan.applied.empty() && plan.need_restart.empty()) {
          spdlog::info("SIGHUP: configuration reloaded, nothing changed");
        } else {
          if (!plan.applied.empty()) {
            running = with_live_keys(running, loaded);
            perception->reconfigure(running);
            spdlog::default_logger()->set_level(spdlog::level::from_str(running.log.level));
            log_interval = std::chrono::duration_cast<Clock::duration>(
                std::chrono::duration<double>(running.status.log_interval_s));
            spdlog::info("SIGHUP: applied {}", joined(plan.applied));
          }
          if (!plan.need_restart.empty())
            spdlog::warn("SIGHUP: {} changed but need a restart; running with the old values", joined(plan.need_restart));
        }
        sd_notify("READY=1");
      } catch (const ConfigError& e) {
        spdlog::error("SIGHUP: configuration refused, running one kept: {}", e.what());
        sd_notify("READY=1");
      }
    }

    const Clock::time_point now = Clock::now();
    {
      const Vlp16Snapshot v = vlp16->snapshot();
      const PerceptionSnapshot p = perception->snapshot();
      HealthSample sample;
      sample.at = now;
      sample.datagrams = v.source.datagrams;
      sample.revolutions = v.stream.assembler.revolutions;
      sample.revolutions_processed = p.revolutions_processed;
      sample.frames_tracked = p.frames_tracked;
      sample.frames_without_pose = p.tracker.frames_without_pose;
      sample.odometry_enabled = p.odometry_enabled;
      sample.odometry_received = p.odometry_received;
      sample.odometry_refused = p.odometry_refused + p.odometry_truncated + p.odometry_stamp_future +
                                p.odometry_stamp_past + p.odometry_implausible;
      sample.hokuyo_enabled = p.hokuyo_enabled;
      sample.hokuyo_scans = p.hokuyo ? p.hokuyo->scans : 0;
      sample.leg_scans = p.leg_scans;
      sample.legs_enabled = p.legs_enabled;
      sample.xtion_enabled = p.xtion_enabled;
      sample.xtion_frames = p.xtion ? p.xtion->pushed : 0;
      sample.depth_frames = p.depth_frames;
      sample.upper_body_enabled = p.upper_body_enabled;
      HealthReport report = monitor.update(sample);
      if (!(report == last_health)) {
        // Logged once per change of the report, not at every tick.
        if (report.state == HealthState::kOk) {
          spdlog::info("health: ok");
        } else {
          for (const std::string& problem : report.problems)
            spdlog::log(report.state == HealthState::kFault ? spdlog::level::err : spdlog::level::warn, "health: {}: {}",
                        to_string(report.state), problem);
        }
        last_health = report;
        std::lock_guard<std::mutex> lock(health_mutex);
        health = std::move(report);
      }
    }
    if (watchdog && now - last_ping >= ping_interval) {
      last_ping = now;
      const std::int64_t deadline_ns = steady_ns() - std::chrono::nanoseconds(kStageDeadline).count();
      std::vector<ThreadHeartbeat> beats = vlp16->heartbeats();
      for (const ThreadHeartbeat& b : perception->heartbeats()) beats.push_back(b);
      const std::vector<std::string> stalled = stalled_threads(beats, deadline_ns);
      if (stalled.empty()) sd_notify("WATCHDOG=1");
      // Each thread once when it stalls and once when it iterates again.
      for (const std::string& t : threads_not_in(stalled, watchdog_stalled))
        spdlog::error("watchdog: {} stopped iterating (nothing for {} s); watchdog pings withheld", t,
                      std::chrono::duration_cast<std::chrono::seconds>(kStageDeadline).count());
      for (const std::string& t : threads_not_in(watchdog_stalled, stalled))
        spdlog::warn("watchdog: {} iterating again{}", t, stalled.empty() ? "; watchdog pings resumed" : "");
      watchdog_stalled = stalled;
    }
    if (now - previous_at >= log_interval) {
      const Vlp16Snapshot current = vlp16->snapshot();
      const double interval_s = seconds_between(previous_at, now);
      revolution_rate_hz.store(interval_s > 0.0 ? static_cast<double>(current.stream.assembler.revolutions -
                                                                      previous.stream.assembler.revolutions) /
                                                      interval_s
                                                : 0.0);
      spdlog::info("{}", stats_line(current, previous, interval_s));
      spdlog::info("{}", perception_stats_line(perception->snapshot()));
      sd_notify("STATUS=" + (last_health.state == HealthState::kOk
                                 ? std::string()
                                 : std::string(to_string(last_health.state)) + ": " + last_health.problems.front() + "; ") +
                status_text(current, previous, interval_s));
      previous = current;
      previous_at = now;
    }
  }

  spdlog::info("{}: stopping", stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
  sd_notify("STOPPING=1\nSTATUS=stopping");
  // Reverse order of start.
  status->stop();
  vlp16->stop();
  perception->stop();
  const Vlp16Snapshot last = vlp16->snapshot();
  const double uptime_s = seconds_between(started, Clock::now());
  spdlog::info("summary after {:.1f} s: {} flushed_partial_revolutions {}", uptime_s,
               stats_line(last, Vlp16Snapshot{}, uptime_s), last.flushed_revolutions);
  spdlog::info("summary: {}", perception_stats_line(perception->snapshot()));
  if (options.ready_file) std::remove(options.ready_file->c_str());
  spdlog::info("motld stopped");
  return 0;
}

}  // namespace motl::daemon
