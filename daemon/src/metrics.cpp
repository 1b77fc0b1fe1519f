#include "motl/daemon/metrics.hpp"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <tuple>
#include <utility>

#include <spdlog/fmt/fmt.h>

#include "motl/daemon/status_report.hpp"
#include "motl/drivers/vlp16_packet.hpp"

namespace motl::daemon {
namespace {

// Appends one family at a time: HELP and TYPE, then its samples, so neither line can repeat.
class Writer {
 public:
  void family(std::string_view name, std::string_view type, std::string_view help) {
    name_ = name;
    out_ += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
  }
  // `labels`: pairs of name and (unescaped) value.
  void sample(double value, std::initializer_list<std::pair<std::string_view, std::string_view>> labels = {},
              std::string_view suffix = {}) {
    out_ += name_;
    out_ += suffix;
    if (labels.size() > 0) {
      out_ += '{';
      bool first = true;
      for (const auto& [label, text] : labels) {
        out_ += fmt::format("{}{}=\"{}\"", first ? "" : ",", label, escape_label_value(text));
        first = false;
      }
      out_ += '}';
    }
    out_ += ' ';
    out_ += number(value);
    out_ += '\n';
  }
  void sample(std::uint64_t value, std::initializer_list<std::pair<std::string_view, std::string_view>> labels = {}) {
    sample(static_cast<double>(value), labels);
  }
  void sample(bool value, std::initializer_list<std::pair<std::string_view, std::string_view>> labels = {}) {
    sample(value ? 1.0 : 0.0, labels);
  }
  std::string take() { return std::move(out_); }

 private:
  // Go's ParseFloat spellings for the non-finite values; integers (every counter) without an
  // exponent up to 2^53, the shortest round-trip form otherwise.
  static std::string number(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
    if (v == std::floor(v) && std::fabs(v) < 9007199254740992.0) return fmt::format("{:.0f}", v);
    return fmt::format("{}", v);
  }

  std::string out_;
  std::string_view name_;
};

double seconds(double ms) { return ms / 1000.0; }

// The stages whose LatencySummary the snapshot holds, by label value.
void latencies(Writer& w, const PerceptionSnapshot& p) {
  const std::pair<std::string_view, const LatencySummary*> stages[] = {
      {"detection", &p.detection_latency}, {"revolution_age", &p.revolution_age},
      {"tracking", &p.tracking_latency},   {"legs", &p.leg_latency},
      {"upper_body", &p.upper_body_latency}};
  w.family("motl_latency_seconds", "summary",
           "Time per item of each stage (revolution_age: a revolution's last firing to its detections), "
           "quantiles over the last 1024 items; _count counts every item.");
  for (const auto& [stage, l] : stages) {
    w.sample(seconds(l->p50_ms), {{"stage", stage}, {"quantile", "0.5"}});
    w.sample(seconds(l->p99_ms), {{"stage", stage}, {"quantile", "0.99"}});
    w.sample(static_cast<double>(l->count), {{"stage", stage}}, "_count");
  }
  w.family("motl_latency_max_seconds", "gauge", "Longest time per item of each stage over the last 1024 items.");
  for (const auto& [stage, l] : stages) w.sample(seconds(l->max_ms), {{"stage", stage}});
  // The same times as a histogram over every item since the start, for rates and aggregation.
  std::vector<std::string> bounds;
  for (const double ms : kLatencyBucketsMs) bounds.push_back(fmt::format("{}", ms / 1000.0));
  w.family("motl_stage_duration_seconds", "histogram",
           "Time per item of each stage since the start (revolution_age: a revolution's last firing to its "
           "detections).");
  for (const auto& [stage, l] : stages) {
    for (std::size_t i = 0; i < bounds.size(); ++i)
      w.sample(static_cast<double>(l->buckets[i]), {{"stage", stage}, {"le", bounds[i]}}, "_bucket");
    w.sample(static_cast<double>(l->count), {{"stage", stage}, {"le", "+Inf"}}, "_bucket");
    w.sample(seconds(l->sum_ms), {{"stage", stage}}, "_sum");
    w.sample(static_cast<double>(l->count), {{"stage", stage}}, "_count");
  }
}

}  // namespace

std::string escape_label_value(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (const char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string metrics_text(const Vlp16Snapshot& v, const PerceptionSnapshot& p, HealthState health, double uptime_s) {
  Writer w;
  w.family("motl_uptime_seconds", "gauge", "Seconds since motld started (monotonic clock).");
  w.sample(uptime_s);
  w.family("motl_health_state", "gauge", "Health of the pipelines: 0 ok, 1 degraded, 2 fault.");
  w.sample(static_cast<double>(static_cast<int>(health)));

  // VLP-16 transport and assembly (README "GET /status", vlp16.*).
  w.family("motl_vlp16_datagrams_total", "counter", "VLP-16 datagrams the transport received and accepted.");
  w.sample(v.source.datagrams);
  w.family("motl_vlp16_drops_total", "counter", "VLP-16 datagrams dropped, by reason (the drops of GET /status).");
  for_each_vlp16_drop(v, [&w](const char* reason, std::uint64_t n) { w.sample(n, {{"reason", reason}}); });
  w.family("motl_vlp16_kernel_drops_total", "counter", "VLP-16 datagrams the kernel dropped (SO_RXQ_OVFL).");
  w.sample(v.source.kernel_drops);
  w.family("motl_vlp16_lost_packets_total", "counter", "VLP-16 packets missing inside revolutions (timestamp gaps).");
  w.sample(v.stream.assembler.lost_packets);
  w.family("motl_vlp16_points_total", "counter", "VLP-16 points produced.");
  w.sample(v.stream.points);
  w.family("motl_revolutions_total", "counter", "VLP-16 revolutions completed.");
  w.sample(v.stream.assembler.revolutions);
  w.family("motl_vlp16_last_revolution_completeness_ratio", "gauge",
           "Fraction of the azimuth bins the last revolution swept.");
  w.sample(v.last_completeness);

  // Queues between threads.
  const std::tuple<std::string_view, std::size_t, std::size_t> queues[] = {
      {"datagrams", v.queue_depth, v.queue_capacity},
      {"revolutions", p.revolution_queue_depth, p.revolution_queue_capacity},
      {"frames", p.frame_queue_depth, p.frame_queue_capacity},
      {"scans", p.scan_queue_depth, p.scan_queue_capacity},
      {"leg_frames", p.leg_frame_queue_depth, p.leg_frame_queue_capacity},
      {"upper_body_frames", p.upper_body_queue_depth, p.upper_body_queue_capacity}};
  w.family("motl_queue_depth", "gauge", "Items waiting in each queue between threads.");
  for (const auto& [queue, depth, capacity] : queues) w.sample(static_cast<double>(depth), {{"queue", queue}});
  w.family("motl_queue_capacity", "gauge", "Size of each queue between threads.");
  for (const auto& [queue, depth, capacity] : queues) w.sample(static_cast<double>(capacity), {{"queue", queue}});
  w.family("motl_queue_drops_total", "counter",
           "Items dropped because a queue was full (datagrams: motl_vlp16_drops_total{reason=\"queue_full\"}).");
  w.sample(p.revolutions_dropped, {{"queue", "revolutions"}});
  w.sample(p.frames_dropped, {{"queue", "frames"}});
  w.sample(p.hokuyo ? p.hokuyo->queue_drops : 0, {{"queue", "scans"}});
  w.sample(p.leg_frames_dropped, {{"queue", "leg_frames"}});
  w.sample(p.xtion ? p.xtion->dropped_queue_full : 0, {{"queue", "depth_frames"}});
  w.sample(p.upper_body_frames_dropped, {{"queue", "upper_body_frames"}});
  w.sample(p.samples_dropped, {{"queue", "samples"}});
  w.sample(p.odometry_dropped, {{"queue", "odometry"}});

  // Detection stages.
  w.family("motl_revolutions_processed_total", "counter", "Revolutions through the 3D detection stage.");
  w.sample(p.revolutions_processed);
  w.family("motl_detections_total", "counter", "Human-sized clusters the 3D detection sent to the tracker.");
  w.sample(p.detections);
  w.family("motl_sensor_connected", "gauge", "1 while the sensor streams, else 0 (also when disabled).");
  w.sample(p.hokuyo && p.hokuyo->state == hokuyo::ClientState::kStreaming, {{"sensor", "hokuyo"}});
  w.sample(p.xtion && p.xtion->state == xtion::ClientState::kStreaming, {{"sensor", "xtion"}});
  w.family("motl_hokuyo_scans_total", "counter", "Hokuyo scans decoded.");
  w.sample(p.hokuyo ? p.hokuyo->scans : 0);
  w.family("motl_leg_detections_total", "counter", "People the leg detector found in Hokuyo scans.");
  w.sample(p.leg_detections);
  w.family("motl_xtion_frames_total", "counter", "Depth frames OpenNI2 raised for the Xtion.");
  w.sample(p.xtion ? p.xtion->frames : 0);
  w.family("motl_xtion_refused_frames_total", "counter", "Xtion depth frames refused, by reason.");
  for (std::size_t i = 0; i < xtion::kRefusalCount; ++i)
    w.sample(p.xtion ? p.xtion->refused[i] : 0, {{"reason", xtion::to_string(static_cast<xtion::Refusal>(i))}});
  w.family("motl_upper_body_detections_total", "counter", "People the upper-body detector found in depth frames.");
  w.sample(p.upper_body_detections);
  w.family("motl_odometry_datagrams_total", "counter", "Odometry datagrams received.");
  w.sample(p.odometry_received);

  // Tracking, output and learner.
  w.family("motl_frames_tracked_total", "counter", "Detection frames through the tracker.");
  w.sample(p.frames_tracked);
  w.family("motl_tracks_live", "gauge", "Tracks alive now.");
  w.sample(static_cast<double>(p.live_tracks));
  w.family("motl_trajectories_total", "counter", "Finished trajectories.");
  w.sample(p.trajectories);
  w.family("motl_human_trajectories_total", "counter", "Finished trajectories labelled human.");
  w.sample(p.human_trajectories);
  w.family("motl_output_datagrams_total", "counter", "JSON output datagrams, by result.");
  w.sample(p.output.sent, {{"result", "sent"}});
  w.sample(p.output.failed, {{"result", "failed"}});
  w.sample(p.output.oversize, {{"result", "oversize"}});
  w.family("motl_learner_iteration", "gauge", "Training iteration of the learner.");
  w.sample(static_cast<double>(p.learner.iteration));
  w.family("motl_learner_samples_total", "counter", "Samples the learner accepted, by label.");
  w.sample(p.learner.positives_seen, {{"label", "positive"}});
  w.sample(p.learner.negatives_seen, {{"label", "negative"}});
  w.family("motl_learner_training_failures_total", "counter", "Trainings that failed.");
  w.sample(p.learner.training_failures);

  latencies(w, p);
  return w.take();
}

}  // namespace motl::daemon
