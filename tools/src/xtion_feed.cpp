#include "xtion_feed.hpp"

#include <algorithm>

namespace motl::tools {

XtionFeed::XtionFeed(XtionFeedOptions options, Source source)
    : options_(std::move(options)), source_(std::move(source)) {
  options_.server.socket_path = options_.socket_path;
  options_.server.pacing = sim::XtionPacing::kLive;
  server_ = std::make_unique<sim::XtionServer>(options_.server);
}

XtionFeed::~XtionFeed() { stop(); }

void XtionFeed::start(std::chrono::steady_clock::time_point wall_zero) {
  thread_ = std::thread([this, wall_zero] { run(wall_zero); });
}

void XtionFeed::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void XtionFeed::run(std::chrono::steady_clock::time_point wall_zero) {
  using Clock = std::chrono::steady_clock;
  XtionFeedFrame frame;
  std::uint64_t n = 0;
  while (!stop_.load() && source_(frame)) {
    frames_.fetch_add(1, std::memory_order_relaxed);
    const auto due = wall_zero + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                     static_cast<double>(frame.receive_ns - options_.timeline_zero_ns) / options_.speed));
    // In slices, so that stop() is never kept waiting by a long gap.
    while (!stop_.load() && Clock::now() < due) std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(50)));
    if (stop_.load()) break;
    ++n;
    if (options_.unplug_after_frames != 0 && n == options_.unplug_after_frames) server_->unplug(2 * kNsPerS);
    if (options_.malformed_every_frames != 0 && n % options_.malformed_every_frames == 0) {
      const auto fault = static_cast<sim::XtionFault>((n / options_.malformed_every_frames) % 4);
      server_->send_malformed(frame.image, frame.device_timestamp_us, fault);
      continue;
    }
    server_->send(frame.image, frame.device_timestamp_us);
  }
}

}  // namespace motl::tools
