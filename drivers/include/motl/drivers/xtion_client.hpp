#pragma once
// Live ASUS Xtion PRO LIVE depth transport through OpenNI2's C++ API: any OpenNI2 depth device
// (the PS1080 driver's real camera, MOTL's simulated one "motl-sim://xtion<socket>", an .oni
// recording opened by its path). It opens the device in one depth mode; each frame OpenNI raises
// is checked and copied into a preallocated pool slot that goes to the owner through a bounded
// SPSC queue (no free slot: the frame is dropped and counted). It reconnects by itself.
//
// Frames: only DEPTH_1_MM (millimetres, 0 = no data) of exactly the opened mode's width and
// height, with a stride of at least width·2 bytes and data of at least stride·height bytes;
// anything else is refused and counted by reason (check_frame). Intrinsics come from the
// stream's fields of view the way OpenNI2 clients compute them (intrinsics_from_fov), or from
// the Xtion's nominal 58.27° × 45.38° when the device reports none. Device timestamps (µs) are
// put on the host timeline (ARCHITECTURE.md "Time") with an OffsetEstimator fed the host time
// each frame was read (within moments of OpenNI raising it); sequence numbers count every frame the device produced since start()
// (its frame-index steps), so a gap is a frame lost (in OpenNI, refused, or dropped).
//
// Reconnection: on the device's disconnect event (OpenNI::DeviceDisconnectedListener), no frame
// for `frame_timeout`, or a failed open, the client closes the device, waits a back-off that
// starts at `backoff_initial` and doubles up to `backoff_max` (back to the start once a connection
// has streamed), enumerates the devices again and reopens. An .oni file plays in real time and
// loops (OpenNI's default); each loop restarts its clock, which the client notices
// (clock_resets) and maps anew.
//
// Threading: start() runs the client on its own thread until stop(). Every OpenNI call of a
// connection is made there, and that thread is the queue's only producer: it waits in
// OpenNI::waitForAnyStream (at most 50 ms, then it looks at stop, the disconnect flag and the
// frame timeout), reads the frame OpenNI raised, checks it and copies it into a free slot,
// allocating nothing. No OpenNI::VideoStream::NewFrameListener is used: its C++ wrapper calls
// OpenNI on OpenNI's frame thread, which registers that thread with Debian's libOpenNI2; that
// library later probes every registered thread with pthread_kill(id, 0) and faults on one that
// has ended (a stream's frame thread ends with the stream). For the same reason the client's
// thread comes from a pool and never ends (OpenNiThread in the .cpp). The disconnect listener
// runs on the driver's thread and only sets a flag and rings the client thread's doorbell.
// try_pop() is the consumer side, for one thread; it maps the device time to the host timeline
// there, so that the clock estimator (which allocates as it learns) stays off the producer.
// stats() may be called from any thread: a snapshot of atomics. The log callback is called
// from the client thread, once per state change (a repeated failure with the same text is not
// logged again) and at most once a second for refused frames.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/depth_image.hpp"
#include "motl/core/time.hpp"
#include "motl/drivers/spsc_queue.hpp"

namespace motl::xtion {

// The Xtion PRO LIVE's nominal depth fields of view (PrimeSense PS1080 reports), for devices
// that report none.
inline constexpr double kNominalHfovRad = 1.017074704;  // 58.27°
inline constexpr double kNominalVfovRad = 0.791989565;  // 45.38°
inline constexpr int kPixelFormatDepth1Mm = 100;        // ONI_PIXEL_FORMAT_DEPTH_1_MM
inline constexpr int kBytesPerPixel = 2;

struct ClientOptions {
  std::string uri;  // "" = the first device OpenNI lists; else a device URI or an .oni path
  int width = 640;  // 640x480@30 or 320x240@60, the Xtion's depth modes
  int height = 480;
  int fps = 30;
  std::chrono::milliseconds frame_timeout{2000};
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{5000};
  std::size_t queue_capacity = 4;  // frames; each slot holds width·height pixels
  // Called on the client thread after a frame was pushed (e.g. to ring the consumer's
  // doorbell). Must not block.
  std::function<void()> on_frame;
  // How far the data timeline runs ahead of the host clock (>= 0; README "Time"), added to each
  // arrival time before the device clock is mapped. Called on the consumer's thread (try_pop).
  std::function<TimeNs()> timeline_lead;
};

enum class ClientState : std::uint8_t { kStopped, kConnecting, kStreaming, kAbsent };
const char* to_string(ClientState state);

// Why a connection (or an attempt) ended.
enum class Disconnect : std::uint8_t {
  kOpenFailed,    // no device, or it could not be opened in the mode
  kDeviceLost,    // OpenNI reported the device disconnected
  kFrameTimeout,  // streaming, but no frame for frame_timeout
};
inline constexpr std::size_t kDisconnectCount = 3;
const char* to_string(Disconnect reason);

// Why a frame was refused.
enum class Refusal : std::uint8_t {
  kPixelFormat,  // not DEPTH_1_MM
  kResolution,   // not the opened mode's width and height
  kStride,       // 0, or less than width·2 bytes
  kDataSize,     // less than stride·height bytes
};
inline constexpr std::size_t kRefusalCount = 4;
const char* to_string(Refusal reason);

struct ClientStats {
  ClientState state = ClientState::kStopped;
  std::uint64_t frames = 0;              // raised by OpenNI (= pushed + dropped + refused)
  std::uint64_t pushed = 0;              // into the queue
  std::uint64_t dropped_queue_full = 0;  // no free slot
  std::array<std::uint64_t, kRefusalCount> refused{};  // by Refusal
  std::uint64_t connects = 0;            // opens that streamed
  std::uint64_t reconnects = 0;          // attempts after the first
  std::array<std::uint64_t, kDisconnectCount> disconnects{};  // by Disconnect
  std::uint64_t clock_resets = 0;        // the device clock went back (a new connection, a looped file)
  std::uint64_t refused_total() const;
  std::uint64_t disconnects_total() const;
};

enum class LogLevel : std::uint8_t { kInfo, kWarning, kError };
using LogCallback = std::function<void(LogLevel level, const std::string& message)>;

// A frame as OpenNI delivers it, without OpenNI's types (check_frame is tested from bytes).
struct FrameView {
  int pixel_format = 0;  // OniPixelFormat code
  int width = 0;
  int height = 0;
  int stride_bytes = 0;
  int data_bytes = 0;
  const void* data = nullptr;
};

// Whether `frame` is a depth image of width × height the copy below can read; the reason if not.
// Pure.
bool check_frame(const FrameView& frame, int width, int height, Refusal& why);
// Copies a frame check_frame accepted into out.depth_mm (row by row, dropping stride padding),
// which must already hold width·height values.
void copy_depth(const FrameView& frame, DepthImage& out);

// The queue between the client thread and the consumer, over `capacity` slots whose pixel
// buffers are allocated once, here. The producer fills a free slot and publishes it; try_pop
// swaps the slot's buffer with the consumer's and gives the slot back (re-reserving it on the
// consumer's thread if the consumer's old buffer was smaller). Contract: one producer thread at
// a time, one consumer thread.
class FrameQueue {
 public:
  // A slot: the image (stamp_ns still 0) and what try_pop needs to stamp it.
  struct Slot {
    DepthImage image;
    std::uint64_t device_us = 0;
    TimeNs arrival_ns = 0;        // host time the frame was raised
    std::uint64_t connection = 0;  // the connection it came on (the device clock is per connection)
  };
  FrameQueue(std::size_t capacity, std::size_t pixels);
  Slot* acquire();       // producer: a free slot, or nullptr when all are queued
  void publish(Slot* slot);  // producer
  Slot* front();         // consumer: the oldest queued slot, or nullptr
  void release_front(DepthImage& out);  // consumer: swaps the front slot's image into out, frees it

 private:
  std::size_t pixels_;
  std::vector<Slot> slots_;
  SpscQueue<Slot*> free_;   // consumer → producer
  SpscQueue<Slot*> ready_;  // producer → consumer
};

// OpenNI::initialize() while any session lives, OpenNI::shutdown() when the last one ends
// (process-wide, thread-safe; OpenNI's own count is not). Throws std::runtime_error with
// OpenNI's extended error if OpenNI cannot initialise (no drivers found). Like every thread that
// calls OpenNI, the one that creates or ends a session should live while the process uses
// OpenNI (see Threading above).
class OpenNiSession {
 public:
  OpenNiSession();
  ~OpenNiSession();
  OpenNiSession(const OpenNiSession&) = delete;
  OpenNiSession& operator=(const OpenNiSession&) = delete;
};

class Client {
 public:
  // Throws std::invalid_argument for a mode other than 640x480@30 or 320x240@60, a zero queue
  // capacity, a non-positive timeout or back-off; std::runtime_error if OpenNI cannot initialise.
  explicit Client(ClientOptions options, LogCallback log = {});
  ~Client();  // stop()
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  void start();  // once
  void stop();   // closes the device and joins the thread; idempotent
  ClientStats stats() const;

  // Consumer: the oldest frame, stamped on the host timeline (out's pixel buffer is swapped with
  // a pool slot's, so a reused `out` costs no allocation). False when the queue is empty.
  bool try_pop(DepthImage& out);
  // Consumer: whether try_pop() would return a frame now (a doorbell's wake-up condition).
  bool frame_ready() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::xtion
