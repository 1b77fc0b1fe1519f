#include "motl/daemon/perception_pipeline.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "motl/core/leg_detector.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "motl/daemon/leg_model_file.hpp"
#include "motl/daemon/test_hooks.hpp"
#include "motl/drivers/odometry_codec.hpp"
#include "motl/drivers/thread_name.hpp"

namespace motl::daemon {

namespace {

using Clock = std::chrono::steady_clock;
// Longest sleep of an idle consumer: producers ring its doorbell, this only bounds heartbeats.
constexpr auto kIdleWait = std::chrono::milliseconds(100);
constexpr auto kReadTimeout = std::chrono::milliseconds(200);

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

TimeNs realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

std::vector<ThreadHeartbeat> PerceptionPipeline::heartbeats() const {
  std::vector<ThreadHeartbeat> beats = {{"motl-detect3d", detection_heartbeat_ns_.load(std::memory_order_relaxed)},
                                        {"motl-tracker", tracker_heartbeat_ns_.load(std::memory_order_relaxed)}};
  if (odometry_thread_.joinable()) beats.push_back({"motl-odometry", odometry_heartbeat_ns_.load(std::memory_order_relaxed)});
  if (legs_thread_.joinable()) beats.push_back({"motl-legs", legs_heartbeat_ns_.load(std::memory_order_relaxed)});
  if (body_thread_.joinable()) beats.push_back({"motl-upperbody", body_heartbeat_ns_.load(std::memory_order_relaxed)});
  return beats;
}

PerceptionPipeline::PerceptionPipeline(const DaemonConfig& config, std::filesystem::path state_dir)
    : options_(perception_options(config)),
      odometry_config_(config.odometry),
      output_config_(config.output),
      learner_(options_.learner, slot_, std::move(state_dir)),
      revolutions_(config.detection.queue_capacity),
      frames_(config.tracker.queue_capacity),
      odometry_(config.odometry.queue_capacity),
      detection_odometry_(config.odometry.queue_capacity),
      hokuyo_config_(config.hokuyo),
      scans_(config.hokuyo.queue_capacity),
      leg_frames_(config.legs.queue_capacity),
      xtion_config_(config.xtion),
      body_frames_(config.upper_body.queue_capacity) {
  odometry_limits_.max_future_ns = static_cast<TimeNs>(config.odometry.max_future_s * 1e9);
  odometry_limits_.max_past_ns = static_cast<TimeNs>(config.odometry.max_past_s * 1e9);
}

PerceptionPipeline::~PerceptionPipeline() { stop(); }

void PerceptionPipeline::start() {
  if (started_) return;
  output_ = std::make_unique<JsonSender>();  // its target may come and go (reconfigure)
  output_->set_target(output_config_.address, output_config_.port);
  output_detections_ = output_config_.detections;
  if (odometry_config_.enabled) {
    UdpSourceOptions udp;
    udp.bind_address = odometry_config_.bind_address;
    udp.ports = {odometry_config_.port};
    udp.sender_filter = odometry_config_.sender;
    udp.rcvbuf_bytes = 256 * 1024;
    odometry_source_ = std::make_unique<UdpSource>(udp);
    odometry_port_ = odometry_source_->bound_ports().at(0);
  }
  // The static detectors' files first: a mode that learns from the legs or the upper bodies
  // cannot run without them (startup error); other modes track without them and say so.
  StaticDetectorFiles files = load_static_detector_files(options_, hokuyo_config_.enabled, xtion_config_.enabled);
  for (const std::string& w : files.warnings) spdlog::warn("{}", w);
  leg_model_ = std::move(files.legs);
  body_template_ = std::move(files.upper_body);
  if (hokuyo_config_.enabled) {
    hokuyo::ClientOptions client;
    client.address = hokuyo_config_.address;
    client.intensity = hokuyo_config_.intensity;
    client.start_step = static_cast<std::uint16_t>(hokuyo_config_.first_step);
    client.end_step = static_cast<std::uint16_t>(hokuyo_config_.last_step);
    client.cluster_count = static_cast<std::uint8_t>(hokuyo_config_.cluster);
    client.scan_interval = static_cast<std::uint8_t>(hokuyo_config_.skip);
    client.scan_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(hokuyo_config_.read_timeout_s * 1000.0));
    client.backoff_initial =
        std::chrono::milliseconds(static_cast<std::int64_t>(hokuyo_config_.reconnect_min_s * 1000.0));
    client.backoff_max = std::chrono::milliseconds(static_cast<std::int64_t>(hokuyo_config_.reconnect_max_s * 1000.0));
    client.on_scan = [this] { scans_bell_.ring(); };
    // The VLP-16 (or the Hokuyo itself) sets the data timeline; a Hokuyo that connects while a
    // recording is replayed faster than real time joins it there (README "Time").
    client.timeline_lead = [this] { return timeline_lead(); };
    hokuyo_ = std::make_unique<hokuyo::Client>(client, scans_, [](hokuyo::LogLevel level, const std::string& message) {
      const auto l = level == hokuyo::LogLevel::kError     ? spdlog::level::err
                     : level == hokuyo::LogLevel::kWarning ? spdlog::level::warn
                                                           : spdlog::level::info;
      spdlog::log(l, "{}", message);  // the client names itself ("hokuyo: ...")
    });
  }
  if (xtion_config_.enabled) {
    xtion::ClientOptions client;
    client.uri = xtion_config_.uri;
    client.width = static_cast<int>(xtion_config_.width);
    client.height = static_cast<int>(xtion_config_.height);
    client.fps = static_cast<int>(xtion_config_.fps);
    client.frame_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(xtion_config_.frame_timeout_s * 1000.0));
    client.backoff_initial =
        std::chrono::milliseconds(static_cast<std::int64_t>(xtion_config_.reconnect_min_s * 1000.0));
    client.backoff_max = std::chrono::milliseconds(static_cast<std::int64_t>(xtion_config_.reconnect_max_s * 1000.0));
    client.queue_capacity = xtion_config_.queue_capacity;
    client.on_frame = [this] { depth_bell_.ring(); };
    client.timeline_lead = [this] { return timeline_lead(); };
    xtion_ = std::make_unique<xtion::Client>(client, [](xtion::LogLevel level, const std::string& message) {
      const auto l = level == xtion::LogLevel::kError     ? spdlog::level::err
                     : level == xtion::LogLevel::kWarning ? spdlog::level::warn
                                                          : spdlog::level::info;
      spdlog::log(l, "{}", message);  // the client names itself ("xtion: ...")
    });
  }
  learner_.start();
  const std::int64_t now = steady_ns();
  for (auto* beat : {&detection_heartbeat_ns_, &tracker_heartbeat_ns_, &odometry_heartbeat_ns_, &legs_heartbeat_ns_,
                     &body_heartbeat_ns_})
    beat->store(now);
  detection_thread_ = std::thread([this] {
    set_thread_name("motl-detect3d");
    detection_loop();
  });
  tracker_thread_ = std::thread([this] {
    set_thread_name("motl-tracker");
    tracker_loop();
  });
  if (odometry_source_) {
    odometry_thread_ = std::thread([this] {
      set_thread_name("motl-odometry");
      odometry_loop();
    });
  }
  if (hokuyo_) {
    legs_done_ = false;
    legs_thread_ = std::thread([this] {
      set_thread_name("motl-legs");
      legs_loop();
    });
    hokuyo_->start();
  }
  if (xtion_) {
    body_done_ = false;
    body_thread_ = std::thread([this] {
      set_thread_name("motl-upperbody");
      upper_body_loop();
    });
    xtion_->start();
  }
  started_ = true;
}

void PerceptionPipeline::stop() {
  if (!started_) return;
  started_ = false;
  if (hokuyo_) hokuyo_->stop();
  stop_legs_ = true;
  scans_bell_.ring();
  if (legs_thread_.joinable()) legs_thread_.join();
  if (xtion_) xtion_->stop();
  stop_body_ = true;
  depth_bell_.ring();
  if (body_thread_.joinable()) body_thread_.join();
  stop_detection_ = true;
  revolutions_bell_.ring();
  if (detection_thread_.joinable()) detection_thread_.join();
  stop_odometry_ = true;
  if (odometry_thread_.joinable()) odometry_thread_.join();
  stop_tracker_ = true;
  tracker_bell_.ring();
  if (tracker_thread_.joinable()) tracker_thread_.join();
  learner_.stop();
}

void PerceptionPipeline::reconfigure(const DaemonConfig& config) {
  const PerceptionOptions next = perception_options(config);
  {
    std::lock_guard<std::mutex> lock(reconfigure_mutex_);
    pending_labels_ = next.tracking.labels;
    labels_pending_.store(true, std::memory_order_release);
  }
  tracker_bell_.ring();
  learner_.reconfigure(next.learner.learner);
  output_detections_ = config.output.detections;
  if (output_) output_->set_target(config.output.address, config.output.port);
  output_config_ = config.output;
}

void PerceptionPipeline::set_live_feed(LiveFeed* feed, std::size_t view_points) {
  feed_ = feed;
  view_points_ = view_points;
}

void PerceptionPipeline::on_revolution(Revolution&& revolution) {
  revolutions_received_.fetch_add(1, std::memory_order_relaxed);
  // A new timeline behind the old one: the data clock follows it back, so that odometry and a
  // joining sensor are checked and placed against it, not against the old pass's lead.
  if (reference_restart_.observe(revolution.end_ns)) {
    data_clock_ns_.store(revolution.end_ns, std::memory_order_relaxed);
    std::lock_guard<std::mutex> lock(timeline_mutex_);
    timeline_ = DataTimeline();  // neither the old pass's packets nor its rate
  }
  advance_data_clock(revolution.end_ns);
  if (!revolutions_.try_push(std::move(revolution))) revolutions_dropped_.fetch_add(1, std::memory_order_relaxed);
  revolutions_bell_.ring();
}

void PerceptionPipeline::on_data_packet(TimeNs stamp_ns, TimeNs host_ns) {
  const TimeNs now = realtime_ns();
  std::lock_guard<std::mutex> lock(timeline_mutex_);
  timeline_.observe(stamp_ns, host_ns, now);
}

// The VLP-16's packets give the lead to within a packet; without them (a Hokuyo-only robot) the
// newest stamp of any sensor does, to within a frame.
TimeNs PerceptionPipeline::timeline_lead() const {
  const TimeNs now = realtime_ns();
  TimeNs lead = std::max<TimeNs>(0, data_clock_ns_.load(std::memory_order_relaxed) - now);
  std::lock_guard<std::mutex> lock(timeline_mutex_);
  return std::max(lead, timeline_.lead_at(now));
}

void PerceptionPipeline::advance_data_clock(TimeNs stamp_ns) {
  TimeNs seen = data_clock_ns_.load(std::memory_order_relaxed);
  while (stamp_ns > seen && !data_clock_ns_.compare_exchange_weak(seen, stamp_ns, std::memory_order_relaxed)) {
  }
}

// Once the VLP-16 has delivered, it alone sets the data clock: a Hokuyo or camera still mapped
// with an old pass's lead (a recording replayed again faster than real time) would otherwise
// raise it back after a timeline restart.
void PerceptionPipeline::advance_data_clock_without_reference(TimeNs stamp_ns) {
  if (revolutions_received_.load(std::memory_order_relaxed) == 0) advance_data_clock(stamp_ns);
}

void PerceptionPipeline::detection_loop() {
  Detection3dStage stage(options_.detection);
  TimelineRestart restart;
  PerceptionSnapshot part;
  while (true) {
    stall_while_asked("motl-detect3d", &stop_detection_);
    detection_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    Revolution* revolution = revolutions_.front();
    if (revolution == nullptr) {
      if (stop_detection_.load()) break;
      revolutions_bell_.wait_for(kIdleWait, [this] { return revolutions_.front() != nullptr || stop_detection_.load(); });
      continue;
    }
    // A new data timeline: the old one's odometry and static map do not apply to it.
    if (restart.observe(revolution->end_ns)) stage.restart_timeline();
    // Odometry up to now: the revolution's pose for the static map.
    Odometry odometry;
    while (detection_odometry_.try_pop(odometry)) stage.add_odometry(odometry);
    // One model snapshot per revolution (ARCHITECTURE.md): training never blocks this thread.
    const std::shared_ptr<const Model> model = slot_.snapshot();
    const Clock::time_point started = Clock::now();
    Bundle bundle;
    stage.process(*revolution, model.get(), bundle.detection);
    if (feed_ != nullptr && feed_->wanted()) bundle.view_points = decimate_points(revolution->points, view_points_, options_.detection.detection.height.sensor_to_robot);
    detection_latency_.record(ms_since(started));
    revolution_age_.record(static_cast<double>(realtime_ns() - revolution->end_ns) / 1e6);
    revolutions_.pop();
    ++part.revolutions_processed;
    part.clusters += bundle.detection.clusters;
    part.detections += bundle.detection.frame.detections.size();
    part.negatives += bundle.detection.negatives.size();
    part.revolutions_with_pose += bundle.detection.pose ? 1 : 0;
    part.static_points += bundle.detection.static_points;
    if (!frames_.try_push(std::move(bundle))) frames_dropped_.fetch_add(1, std::memory_order_relaxed);
    tracker_bell_.ring();
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    detection_part_ = part;
  }
  detection_done_ = true;
  tracker_bell_.ring();
}

void PerceptionPipeline::legs_loop() {
  std::unique_ptr<LegDetector> detector;
  if (leg_model_) detector = std::make_unique<LegDetector>(leg_model_, options_.hokuyo_mount, options_.legs);
  PerceptionSnapshot part;
  part.legs_enabled = detector != nullptr;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    legs_part_ = part;
  }
  while (true) {
    stall_while_asked("motl-legs", &stop_legs_);
    legs_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    LaserScan* scan = scans_.front();
    if (scan == nullptr) {
      if (stop_legs_.load()) break;
      scans_bell_.wait_for(kIdleWait, [this] { return scans_.front() != nullptr || stop_legs_.load(); });
      continue;
    }
    advance_data_clock_without_reference(scan->stamp_ns());
    if (detector) {
      const Clock::time_point started = Clock::now();
      DetectionFrame frame = detector->detect(*scan);
      leg_latency_.record(ms_since(started));
      ++part.leg_scans;
      part.leg_detections += frame.detections.size();
      if (!leg_frames_.try_push(std::move(frame))) leg_frames_dropped_.fetch_add(1, std::memory_order_relaxed);
      tracker_bell_.ring();
    }
    scans_.pop();
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    legs_part_ = part;
  }
  legs_done_ = true;
  tracker_bell_.ring();
}

void PerceptionPipeline::upper_body_loop() {
  std::unique_ptr<UpperBodyDetector> detector;
  if (body_template_) detector = std::make_unique<UpperBodyDetector>(body_template_, options_.xtion_mount, options_.upper_body);
  PerceptionSnapshot part;
  part.upper_body_enabled = detector != nullptr;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    body_part_ = part;
  }
  DepthImage image;  // its pixel buffer is swapped with the client's pool: no allocation per frame
  while (true) {
    stall_while_asked("motl-upperbody", &stop_body_);
    body_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    if (!xtion_->try_pop(image)) {
      if (stop_body_.load()) break;
      depth_bell_.wait_for(kIdleWait, [this] { return xtion_->frame_ready() || stop_body_.load(); });
      continue;
    }
    advance_data_clock_without_reference(image.stamp_ns);
    if (detector) {
      const Clock::time_point started = Clock::now();
      DetectionFrame frame = detector->detect(image);
      body_latency_.record(ms_since(started));
      ++part.depth_frames;
      part.upper_body_detections += frame.detections.size();
      if (!body_frames_.try_push(std::move(frame))) body_frames_dropped_.fetch_add(1, std::memory_order_relaxed);
      tracker_bell_.ring();
    }
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    body_part_ = part;
  }
  body_done_ = true;
  tracker_bell_.ring();
}

void PerceptionPipeline::odometry_loop() {
  Datagram datagram;
  while (!stop_odometry_.load()) {
    stall_while_asked("motl-odometry", &stop_odometry_);
    odometry_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    if (odometry_source_->read(datagram, kReadTimeout) != ReadResult::kDatagram) continue;
    odometry::Datagram decoded;
    if (odometry::decode(datagram.bytes.data(), datagram.size, decoded) != odometry::DecodeError::kNone) {
      odometry_refused_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    // The reference is the data timeline: the receive time, moved by the data's lead when it
    // runs ahead of the host clock (a recording replayed faster than real time: the sensor clocks
    // are mapped with a bounded slew, so their data keep the recorded pace; README "Time").
    const TimeNs reference_ns = datagram.host_stamp_ns + timeline_lead();
    const OdometryCheck check = check_odometry(decoded.odometry, reference_ns, odometry_limits_);
    if (check != OdometryCheck::kOk) {
      const std::uint64_t n = odometry_checks_[static_cast<std::size_t>(check)].fetch_add(1) + 1;
      if ((n & (n - 1)) == 0)  // 1st, 2nd, 4th, 8th...: a flood cannot flood the log
        spdlog::warn("odometry: refused a message ({}): stamp {} ns, received at {} ns; {} so far", to_string(check),
                     decoded.odometry.stamp_ns, datagram.host_stamp_ns, n);
      continue;
    }
    odometry_received_.fetch_add(1, std::memory_order_relaxed);
    if (!odometry_.try_push(decoded.odometry)) odometry_dropped_.fetch_add(1, std::memory_order_relaxed);
    // The 3D detection thread's own queue (one consumer per queue): the static map's poses. It
    // drains it once per revolution, so it needs no doorbell.
    if (!detection_odometry_.try_push(decoded.odometry)) odometry_dropped_.fetch_add(1, std::memory_order_relaxed);
    tracker_bell_.ring();
  }
}

void PerceptionPipeline::tracker_loop() {
  TrackingStage stage(options_.tracking);
  PerceptionSnapshot part;
  auto hand_over = [this, &part](const std::vector<Sample>& samples) {
    for (const Sample& s : samples) {
      if (!learner_.push(s)) ++part.samples_dropped;
    }
  };
  auto account = [&part](const TrackingOutput& out) {
    part.trajectories += out.trajectories.size();
    for (const TrajectoryDiagnostics& t : out.trajectories) {
      if (t.decision == TrajectoryDecision::kHuman) ++part.human_trajectories;
    }
    part.positives += out.positives.size();
  };
  std::int64_t model_iteration = -1;  // of the newest 3D frame
  TimelineRestart restart;
  TimeNs last_3d_ns = 0;
  ViewFrameBuilder view(view_sensors(options_, hokuyo_ != nullptr, xtion_ != nullptr));
  bool was_viewed = false;
  auto publish = [this, &part, &stage] {
    part.tracker = stage.tracker().counters();
    part.live_tracks = stage.tracker().tracks().size();
    part.merge = stage.merger().counters();
    part.frames_ignored = stage.ignored_frames();
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    tracker_part_ = part;
  };
  while (true) {
    stall_while_asked("motl-tracker", &stop_tracker_);
    tracker_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    if (labels_pending_.load(std::memory_order_acquire)) {  // a reload's thresholds
      std::lock_guard<std::mutex> lock(reconfigure_mutex_);
      stage.set_label_options(pending_labels_);
      labels_pending_.store(false, std::memory_order_release);
    }
    Bundle* bundle = frames_.front();
    if (bundle != nullptr && restart.observe(bundle->detection.frame.stamp_ns)) {
      // A new data timeline (the 3D frames started again further back: a recording replayed
      // again faster than real time). The frames still queued are tracked, the live tracks end
      // and are labelled as at a stop; the tracker and the merger start afresh, before the new
      // timeline's odometry comes in.
      TrackingOutput out;
      part.frames_tracked += stage.restart_timeline(out);
      hand_over(out.positives);
      account(out);
      view.add_trajectories(out.trajectories);
      ++part.timeline_restarts;
      spdlog::info("tracking: the data timeline started again {:.1f} s back (a recording replayed again faster than "
                   "real time, or the host clock stepped back): {} trajectories ended, odometry and tracking start "
                   "afresh",
                   static_cast<double>(last_3d_ns - bundle->detection.frame.stamp_ns) / 1e9,
                   out.trajectories.size());
    }
    if (bundle != nullptr) last_3d_ns = bundle->detection.frame.stamp_ns;
    // Odometry first: it covers the frames that follow (the tracker interpolates the pose).
    Odometry odometry;
    while (odometry_.try_pop(odometry)) stage.add_odometry(odometry);
    DetectionFrame* legs = leg_frames_.front();
    DetectionFrame* bodies = body_frames_.front();
    if (bundle == nullptr && legs == nullptr && bodies == nullptr) {
      const auto all_done = [this] { return detection_done_.load() && legs_done_.load() && body_done_.load(); };
      if (stop_tracker_.load() && all_done()) break;
      tracker_bell_.wait_for(kIdleWait, [this, &all_done] {
        return frames_.front() != nullptr || leg_frames_.front() != nullptr || body_frames_.front() != nullptr ||
               odometry_.front() != nullptr || (stop_tracker_.load() && all_done());
      });
      continue;
    }
    const Clock::time_point started = Clock::now();
    TrackingOutput out;
    const bool viewed = feed_ != nullptr && feed_->wanted();
    if (viewed && !was_viewed) view.clear_detections();  // none kept from an earlier viewer
    was_viewed = viewed;
    bool view_due = false;  // a 3D frame came: the live view gets a frame
    // Every frame goes through the merger (stamp order across the detectors); the 3D frame's
    // negatives go to the learner at once, they need no track.
    if (bundle != nullptr) {
      model_iteration = bundle->detection.model_iteration;
      if (output_->enabled() && output_detections_.load(std::memory_order_relaxed))
        output_->send(detections_json(bundle->detection.frame, bundle->detection.model_iteration));
      hand_over(bundle->detection.negatives);
      if (viewed) {
        view.add_detections(bundle->detection.frame);
        view.set_points(std::move(bundle->view_points));
        view_due = true;
      }
      stage.add(std::move(bundle->detection.frame));
      frames_.pop();
    }
    if (legs != nullptr) {
      if (output_->enabled() && output_detections_.load(std::memory_order_relaxed)) output_->send(detections_json(*legs, model_iteration));
      if (viewed) view.add_detections(*legs);
      stage.add(std::move(*legs));
      leg_frames_.pop();
    }
    if (bodies != nullptr) {
      if (output_->enabled() && output_detections_.load(std::memory_order_relaxed)) output_->send(detections_json(*bodies, model_iteration));
      if (viewed) view.add_detections(*bodies);
      stage.add(std::move(*bodies));
      body_frames_.pop();
    }
    const std::size_t tracked = stage.process_ready(out);
    hand_over(out.positives);
    account(out);
    if (output_->enabled() && tracked > 0) output_->send(tracks_json(stage.tracker(), model_iteration));
    view.add_trajectories(out.trajectories);
    // Built here, serialised on the status server's thread (LiveFeed); counted in the latency.
    if (view_due) feed_->publish(view.build(stage.tracker(), model_iteration));
    tracking_latency_.record(ms_since(started));
    part.frames_tracked += tracked;
    publish();
  }
  // Stop: the live tracks end here, and what they taught is not lost.
  TrackingOutput out;
  stage.finish(out);
  hand_over(out.positives);
  account(out);
  publish();
}

PerceptionSnapshot PerceptionPipeline::snapshot() const {
  PerceptionSnapshot s;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    s = tracker_part_;
    const PerceptionSnapshot& d = detection_part_;
    s.revolutions_processed = d.revolutions_processed;
    s.clusters = d.clusters;
    s.detections = d.detections;
    s.negatives = d.negatives;
    s.revolutions_with_pose = d.revolutions_with_pose;
    s.static_points = d.static_points;
    s.legs_enabled = legs_part_.legs_enabled;
    s.leg_scans = legs_part_.leg_scans;
    s.leg_detections = legs_part_.leg_detections;
    s.upper_body_enabled = body_part_.upper_body_enabled;
    s.depth_frames = body_part_.depth_frames;
    s.upper_body_detections = body_part_.upper_body_detections;
  }
  s.xtion_enabled = xtion_ != nullptr;
  if (xtion_) s.xtion = xtion_->stats();
  s.upper_body_frames_dropped = body_frames_dropped_.load();
  s.upper_body_latency = body_latency_.summary();
  s.upper_body_queue_depth = body_frames_.size();
  s.upper_body_queue_capacity = body_frames_.capacity();
  s.hokuyo_enabled = hokuyo_ != nullptr;
  if (hokuyo_) s.hokuyo = hokuyo_->stats();
  s.leg_frames_dropped = leg_frames_dropped_.load();
  s.leg_latency = leg_latency_.summary();
  s.scan_queue_depth = scans_.size();
  s.scan_queue_capacity = scans_.capacity();
  s.leg_frame_queue_depth = leg_frames_.size();
  s.leg_frame_queue_capacity = leg_frames_.capacity();
  s.revolutions_received = revolutions_received_.load();
  s.revolutions_dropped = revolutions_dropped_.load();
  s.frames_dropped = frames_dropped_.load();
  s.detection_latency = detection_latency_.summary();
  s.revolution_age = revolution_age_.summary();
  s.tracking_latency = tracking_latency_.summary();
  s.revolution_queue_depth = revolutions_.size();
  s.revolution_queue_capacity = revolutions_.capacity();
  s.frame_queue_depth = frames_.size();
  s.frame_queue_capacity = frames_.capacity();
  s.odometry_enabled = odometry_config_.enabled;
  s.odometry_port = odometry_port_;
  s.odometry_received = odometry_received_.load();
  s.odometry_refused = odometry_refused_.load();
  s.odometry_stamp_future = odometry_checks_[static_cast<std::size_t>(OdometryCheck::kFuture)].load();
  s.odometry_stamp_past = odometry_checks_[static_cast<std::size_t>(OdometryCheck::kPast)].load();
  s.odometry_implausible = odometry_checks_[static_cast<std::size_t>(OdometryCheck::kImplausible)].load() +
                           odometry_checks_[static_cast<std::size_t>(OdometryCheck::kNonFinite)].load();
  s.odometry_dropped = odometry_dropped_.load();
  if (odometry_source_) {
    const SourceStats source = odometry_source_->stats();
    s.odometry_truncated = source.truncated;
    s.odometry_filtered = source.filtered;
  }
  s.output_enabled = output_ && output_->enabled();
  if (output_) s.output = output_->counters();
  s.learner = learner_.stats();
  const std::shared_ptr<const Model> model = slot_.snapshot();
  s.model_iteration = model ? static_cast<std::int64_t>(model->iteration()) : -1;
  return s;
}

namespace {

std::string latency_json(const LatencySummary& l) {
  return fmt::format("{{\"count\":{},\"p50_ms\":{:.3f},\"p99_ms\":{:.3f},\"max_ms\":{:.3f}}}", l.count, l.p50_ms,
                     l.p99_ms, l.max_ms);
}

}  // namespace

std::string perception_status_json(const PerceptionSnapshot& s) {
  const LearnerStats& l = s.learner;
  std::string d = fmt::format(
      "\"detection\":{{\"revolutions_received\":{},\"revolutions_processed\":{},\"revolutions_dropped\":{},"
      "\"clusters\":{},\"detections\":{},\"negatives\":{},\"revolutions_with_pose\":{},\"static_points\":{},"
      "\"frames_dropped\":{},\"queue_depth\":{},\"queue_capacity\":{},\"latency\":{},\"revolution_age\":{}}}",
      s.revolutions_received, s.revolutions_processed, s.revolutions_dropped, s.clusters, s.detections, s.negatives,
      s.revolutions_with_pose, s.static_points, s.frames_dropped, s.revolution_queue_depth,
      s.revolution_queue_capacity, latency_json(s.detection_latency), latency_json(s.revolution_age));
  std::string t = fmt::format(
      "\"tracking\":{{\"frames\":{},\"queue_depth\":{},\"queue_capacity\":{},\"live_tracks\":{},\"tracks_born\":{},"
      "\"tracks_lost\":{},\"out_of_order_frames\":{},\"duplicate_detections\":{},\"trajectories\":{},"
      "\"human_trajectories\":{},\"positives\":{},\"samples_dropped\":{},\"timeline_restarts\":{},\"latency\":{}}}",
      s.frames_tracked, s.frame_queue_depth, s.frame_queue_capacity, s.live_tracks, s.tracker.tracks_born,
      s.tracker.tracks_lost, s.tracker.out_of_order_frames, s.tracker.duplicate_detections, s.trajectories,
      s.human_trajectories, s.positives, s.samples_dropped, s.timeline_restarts, latency_json(s.tracking_latency));
  std::string o = fmt::format(
      "\"odometry\":{{\"enabled\":{},\"port\":{},\"received\":{},\"refused\":{},\"truncated\":{},"
      "\"stamp_future\":{},\"stamp_past\":{},\"implausible\":{},\"filtered\":{},\"dropped\":{},"
      "\"frames_without_pose\":{}}}",
      s.odometry_enabled, s.odometry_port, s.odometry_received, s.odometry_refused, s.odometry_truncated,
      s.odometry_stamp_future, s.odometry_stamp_past, s.odometry_implausible, s.odometry_filtered,
      s.odometry_dropped, s.tracker.frames_without_pose);
  std::string n = fmt::format(
      "\"learner\":{{\"model_iteration\":{},\"iteration\":{},\"positives\":{},\"negatives\":{},\"positives_seen\":{},"
      "\"negatives_seen\":{},\"samples_received\":{},\"samples_dropped\":{},\"samples_rejected\":{},"
      "\"training\":{},\"halted\":{},\"last_training_s\":{:.3f},\"stability\":{:.5f},\"training_failures\":{},"
      "\"trainings_abandoned\":{},\"save_failures\":{},\"saving_failed\":{}}}",
      s.model_iteration, l.iteration, l.positives, l.negatives, l.positives_seen, l.negatives_seen,
      l.samples_received, l.samples_dropped, l.samples_rejected, l.training, l.halted, l.last_training_s, l.stability,
      l.training_failures, l.trainings_abandoned, l.save_failures, l.saving_failed);
  std::string out = fmt::format("\"output\":{{\"enabled\":{},\"sent\":{},\"failed\":{},\"oversize\":{}}}",
                                s.output_enabled, s.output.sent, s.output.failed, s.output.oversize);
  const std::string sensors = sensor_status_json(s);  // {"hokuyo":...,"legs":...,"merge":...}
  return "{" + d + "," + t + "," + o + "," + n + "," + out + "," + sensors.substr(1);
}

std::string perception_stats_line(const PerceptionSnapshot& s) {
  std::string hokuyo;
  if (s.hokuyo) {
    hokuyo = fmt::format(", hokuyo {} {:.1f} Hz scans {} (dropped {}, errors {}, reconnects {}) legs {}",
                         hokuyo::to_string(s.hokuyo->state), s.hokuyo->scan_rate_hz, s.hokuyo->scans,
                         s.hokuyo->queue_drops + s.leg_frames_dropped, s.hokuyo->stream.drops(), s.hokuyo->reconnects,
                         s.leg_detections);
  }
  if (s.xtion) {
    hokuyo += fmt::format(", xtion {} frames {} (dropped {}, refused {}, reconnects {}) upper bodies {}",
                          xtion::to_string(s.xtion->state), s.xtion->frames,
                          s.xtion->dropped_queue_full + s.upper_body_frames_dropped, s.xtion->refused_total(),
                          s.xtion->reconnects, s.upper_body_detections);
  }
  return fmt::format(
      "learning: revolutions {} (dropped {}) detection p50 {:.2f} ms p99 {:.2f} ms, tracks {} live {} born, "
      "trajectories {} human {}, samples +{} -{} (dropped {}), model iteration {}{}",
      s.revolutions_processed, s.revolutions_dropped, s.detection_latency.p50_ms, s.detection_latency.p99_ms,
      s.live_tracks, s.tracker.tracks_born, s.trajectories, s.human_trajectories, s.learner.positives_seen,
      s.learner.negatives_seen, s.samples_dropped + s.learner.samples_dropped, s.model_iteration,
      s.learner.training ? " (training)" : "") + hokuyo;
}

}  // namespace motl::daemon
