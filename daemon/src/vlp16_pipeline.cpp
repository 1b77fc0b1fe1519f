#include "motl/daemon/vlp16_pipeline.hpp"
#include "motl/drivers/thread_name.hpp"

#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

namespace motl::daemon {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

vlp16::StreamOptions stream_options(const Vlp16PipelineOptions& o) {
  vlp16::StreamOptions s;
  s.data_port = o.data_port;
  s.position_port = o.position_port;
  s.assembler.cut_azimuth_deg = o.cut_azimuth_deg;
  return s;
}

// How often the assembly thread publishes while it never finds the queue empty, and the longest
// it sleeps when it does (the receiver rings it awake for each datagram).
constexpr auto kPublishInterval = std::chrono::milliseconds(100);
constexpr auto kIdleWait = std::chrono::milliseconds(100);
constexpr auto kErrorLogInterval = std::chrono::seconds(5);

}  // namespace

Vlp16Pipeline::Vlp16Pipeline(std::unique_ptr<DatagramSource> source, Vlp16PipelineOptions options,
                             RevolutionSink sink)
    : source_(std::move(source)),
      options_(options),
      sink_(std::move(sink)),
      queue_(options.queue_capacity),
      stream_(stream_options(options)) {
  published_.queue_capacity = queue_.capacity();
}

Vlp16Pipeline::~Vlp16Pipeline() { stop(); }

void Vlp16Pipeline::start() {
  if (receiver_.joinable() || assembly_.joinable()) return;
  const std::int64_t now = steady_ns();
  receiver_heartbeat_ns_.store(now);
  assembly_heartbeat_ns_.store(now);
  assembly_ = std::thread([this] {
    set_thread_name("motl-assembly");
    assembly_loop();
  });
  receiver_ = std::thread([this] {
    set_thread_name("motl-vlp16-rx");
    receive_loop();
  });
}

std::vector<ThreadHeartbeat> Vlp16Pipeline::heartbeats() const {
  if (finished()) return {};
  return {{"motl-vlp16-rx", receiver_heartbeat_ns()}, {"motl-assembly", assembly_heartbeat_ns()}};
}

void Vlp16Pipeline::stop() {
  stop_requested_.store(true, std::memory_order_release);
  if (receiver_.joinable()) receiver_.join();
  if (assembly_.joinable()) assembly_.join();
}

// Receiver thread: read and try_push, nothing else.
void Vlp16Pipeline::receive_loop() {
  Datagram datagram{};
  while (!stop_requested_.load(std::memory_order_acquire)) {
    const ReadResult result = source_->read(datagram, options_.read_timeout);
    receiver_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    if (result == ReadResult::kEndOfStream) {
      source_ended_.store(true, std::memory_order_release);
      break;
    }
    if (result == ReadResult::kDatagram) {
      if (!queue_.try_push(datagram)) queue_full_.fetch_add(1, std::memory_order_relaxed);
      queue_bell_.ring();
    }
  }
  receiver_done_.store(true, std::memory_order_release);
  queue_bell_.ring();
}

// Assembly thread: decode, assemble, hand revolutions on, publish counters.
void Vlp16Pipeline::assembly_loop() {
  std::vector<Revolution> completed;
  auto emit = [&](Revolution&& revolution) {
    {
      const std::lock_guard<std::mutex> lock(published_mutex_);
      published_.last_completeness = revolution.completeness;
      published_.last_revolution_points = static_cast<std::uint32_t>(revolution.points.size());
      published_.last_revolution_end_ns = revolution.end_ns;
    }
    if (sink_) sink_(std::move(revolution));
  };
  for (;;) {
    // Read the receiver's state before looking at the queue: once it is done, an empty queue
    // stays empty.
    const bool receiver_done = receiver_done_.load(std::memory_order_acquire);
    Datagram* datagram = queue_.front();
    assembly_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed);
    if (datagram == nullptr) {
      publish(true);
      if (receiver_done) break;
      queue_bell_.wait_for(kIdleWait, [this] {
        return queue_.front() != nullptr || receiver_done_.load(std::memory_order_acquire);
      });
      continue;
    }
    const std::uint64_t data_packets = stream_.counters().data_packets;
    const vlp16::DecodeError error = stream_.add(*datagram, completed);
    if (options_.on_data_packet && stream_.counters().data_packets != data_packets)
      options_.on_data_packet(stream_.last_data_stamp_ns(), datagram->host_stamp_ns);
    queue_.pop();
    dirty_ = true;
    if (error != vlp16::DecodeError::kNone) {
      ++errors_since_log_;
      const auto now = Clock::now();
      if (now - last_error_log_ >= kErrorLogInterval) {
        // An off-timeline packet leaves last_error alone (it keeps the clock step's account), so
        // last_error says nothing about it.
        const std::string& why = stream_.last_error();
        const bool explained = error != vlp16::DecodeError::kOffTimeline && !why.empty();
        spdlog::warn("vlp16: dropped datagram: {}{}; {} drop(s) since the last warning, next warning in >= {} s",
                     vlp16::to_string(error), explained ? " (" + why + ")" : std::string(), errors_since_log_,
                     std::chrono::duration_cast<std::chrono::seconds>(kErrorLogInterval).count());
        last_error_log_ = now;
        errors_since_log_ = 0;
      }
    }
    if (stream_.counters().clock_resets != clock_resets_logged_) {
      clock_resets_logged_ = stream_.counters().clock_resets;
      spdlog::warn("vlp16: {} (clock reset {})", stream_.last_error(), clock_resets_logged_);
    }
    for (Revolution& revolution : completed) emit(std::move(revolution));
    completed.clear();
    publish(false);
  }
  // Drained after the receiver stopped: flush the revolution in progress.
  if (std::optional<Revolution> last = stream_.finish()) {
    {
      const std::lock_guard<std::mutex> lock(published_mutex_);
      ++published_.flushed_revolutions;
    }
    emit(std::move(*last));
  }
  dirty_ = true;
  publish(true);
  assembly_done_.store(true, std::memory_order_release);
}

void Vlp16Pipeline::publish(bool force) {
  if (!dirty_) return;
  const auto now = Clock::now();
  if (!force && now - last_publish_ < kPublishInterval) return;
  last_publish_ = now;
  dirty_ = false;
  const std::lock_guard<std::mutex> lock(published_mutex_);
  published_.stream = stream_.counters();
  if (published_.last_error != stream_.last_error()) published_.last_error = stream_.last_error();
}

Vlp16Snapshot Vlp16Pipeline::snapshot() const {
  Vlp16Snapshot s;
  {
    const std::lock_guard<std::mutex> lock(published_mutex_);
    s = published_;
  }
  s.source = source_->stats();
  s.queue_full = queue_full_.load(std::memory_order_relaxed);
  s.queue_depth = queue_.size();
  s.queue_capacity = queue_.capacity();
  s.source_ended = source_ended_.load(std::memory_order_acquire);
  return s;
}

}  // namespace motl::daemon
