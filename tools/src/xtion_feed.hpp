#pragma once
// A live simulated Xtion for `motl sim --xtion-socket` and `motl replay --xtion-socket`: depth
// frames from a source (the renderer, or a recording's xtion.oni) served to MOTL's OpenNI2 driver
// plugin on a socket (sim::XtionServer), each at its receive time on the wall clock: the time
// from `timeline_zero_ns` divided by the speed, after the feed's start. Faults for tests: the
// camera unplugged for 2 s after N frames, or every Nth frame one the driver must refuse.
//
// The source runs on the feed's own thread (start() to stop()); the rest is the owner's.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "motl/core/depth_image.hpp"
#include "motl/sim/xtion_server.hpp"

namespace motl::tools {

struct XtionFeedFrame {
  DepthImage image;
  std::uint64_t device_timestamp_us = 0;
  TimeNs receive_ns = 0;  // on the source's timeline
};

struct XtionFeedOptions {
  std::string socket_path;
  sim::XtionServerOptions server;  // hello (mode, fields of view, serial); socket_path is set from above
  double speed = 1.0;              // > 0
  TimeNs timeline_zero_ns = 0;     // the source's time that is the feed's start
  std::uint64_t unplug_after_frames = 0;    // 0: never
  std::uint64_t malformed_every_frames = 0; // 0: never
};

class XtionFeed {
 public:
  // The next frame; false at the end of the source.
  using Source = std::function<bool(XtionFeedFrame&)>;
  // Throws std::runtime_error when the socket cannot be created.
  XtionFeed(XtionFeedOptions options, Source source);
  ~XtionFeed();  // stop()

  void start(std::chrono::steady_clock::time_point wall_zero);
  void stop();
  sim::XtionServerCounters counters() const { return server_->counters(); }
  std::string uri() const { return server_->uri(); }
  std::uint64_t frames_read() const { return frames_.load(); }

 private:
  void run(std::chrono::steady_clock::time_point wall_zero);

  XtionFeedOptions options_;
  Source source_;
  std::unique_ptr<sim::XtionServer> server_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_{0};
  std::thread thread_;
};

}  // namespace motl::tools
