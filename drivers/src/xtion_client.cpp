// Live Xtion depth transport over OpenNI2's C++ API: the frame callback (check, copy, push), the
// reconnecting client thread, and the host-timeline stamping on the consumer side.

#include "motl/drivers/xtion_client.hpp"
#include "motl/drivers/thread_name.hpp"

#include <dlfcn.h>
#include <link.h>
#include <time.h>

#include <OpenNI.h>

#include <algorithm>
#include <cassert>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "motl/core/clock_sync.hpp"
#include "motl/drivers/doorbell.hpp"

namespace motl::xtion {

using SteadyClock = std::chrono::steady_clock;

namespace {

// The longest the client thread waits in OpenNI for a frame before it looks at its flags (stop,
// device lost, frame timeout): what stop() can take.
constexpr auto kTick = std::chrono::milliseconds(50);
constexpr auto kRefusalLogPeriod = std::chrono::seconds(1);
constexpr std::int64_t kMaxIndexGap = 1000;  // frame-index steps beyond this are a new count, not a gap
constexpr double kPi = 3.14159265358979323846;

TimeNs realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<TimeNs>(t.tv_sec) * kNsPerS + t.tv_nsec;
}

std::mutex g_openni_mutex;
int g_openni_sessions = 0;

// Keeps every OpenNI2 driver plugin that initialize() has loaded in memory for the rest of the
// process. Debian's libOniFile allocates objects in its static initialisers and never frees them,
// and libOpenNI2 unloads its drivers at shutdown(), so each shutdown and initialize (a test's
// sessions one after another, or a camera coming back once nothing held a session) leaked those
// objects again: xtion_client_test's 16 sessions leaked 182 KB, 7.8 KB with the drivers pinned.
// And LeakSanitizer, finding allocations of a module that is gone, could not name it. Pinned, a
// driver's initialisers run once per process, and leak reports name the driver (tools/lsan.supp
// suppresses Debian's, by name).
void pin_openni_drivers() {
  std::vector<std::string> drivers;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* out) {
        if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, "/OpenNI2/Drivers/") != nullptr) {
          static_cast<std::vector<std::string>*>(out)->emplace_back(info->dlpi_name);
        }
        return 0;
      },
      &drivers);
  // RTLD_NOLOAD with RTLD_NODELETE marks a loaded object as never to be unloaded (glibc, dlopen(3));
  // the reference it takes is never given back, on purpose.
  for (const std::string& path : drivers) (void)dlopen(path.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE);
}

// A thread for OpenNI calls that never ends. Debian's libOpenNI2 keeps an error buffer for every
// thread that has called it, and a thread calling it for the first time looks for the buffers
// of threads that are gone with pthread_kill(id, 0). On the id of a thread that has exited and
// been joined, once glibc has unmapped that thread's stack, that read faults (it did in
// xtion_client_test: oniDeviceOpenEx crashed in a new client's thread after earlier clients'
// threads had come and gone). So the client's thread comes from this pool: when a client stops,
// its thread waits for the next client instead of ending. The pool is never destroyed (its
// threads outlive main and are ended with the process).
class OpenNiThread {
 public:
  void start(std::function<void()> job) {
    Pool& pool = Pool::instance();
    {
      std::lock_guard<std::mutex> lock(pool.mutex);
      if (!pool.idle.empty()) {
        worker_ = pool.idle.back();
        pool.idle.pop_back();
      }
    }
    if (worker_ == nullptr) {
      worker_ = new Worker;  // owned by the pool from now on
      std::thread([w = worker_] {
        set_thread_name("motl-xtion");
        w->loop();
      }).detach();
    }
    std::lock_guard<std::mutex> lock(worker_->mutex);
    worker_->job = std::move(job);
    worker_->busy = true;
    worker_->cv.notify_all();
  }
  // Waits until the job returned.
  void join() {
    if (worker_ == nullptr) return;
    std::unique_lock<std::mutex> lock(worker_->mutex);
    worker_->cv.wait(lock, [&] { return !worker_->busy; });
    worker_ = nullptr;
  }

 private:
  struct Worker {
    std::mutex mutex;
    std::condition_variable cv;
    std::function<void()> job;
    bool busy = false;
    void loop() {
      for (;;) {
        std::function<void()> next;
        {
          std::unique_lock<std::mutex> lock(mutex);
          cv.wait(lock, [&] { return static_cast<bool>(job); });
          next = std::move(job);
          job = nullptr;
        }
        next();
        {
          std::lock_guard<std::mutex> lock(mutex);
          busy = false;
          cv.notify_all();
        }
        Pool& pool = Pool::instance();
        std::lock_guard<std::mutex> lock(pool.mutex);
        pool.idle.push_back(this);
      }
    }
  };
  struct Pool {
    static Pool& instance() {
      static Pool* pool = new Pool;  // never destroyed, like its threads
      return *pool;
    }
    std::mutex mutex;
    std::vector<Worker*> idle;
  };
  Worker* worker_ = nullptr;
};

}  // namespace

const char* to_string(ClientState state) {
  switch (state) {
    case ClientState::kStopped: return "stopped";
    case ClientState::kConnecting: return "connecting";
    case ClientState::kStreaming: return "streaming";
    case ClientState::kAbsent: return "absent";
  }
  return "unknown";
}

const char* to_string(Disconnect reason) {
  switch (reason) {
    case Disconnect::kOpenFailed: return "open_failed";
    case Disconnect::kDeviceLost: return "device_lost";
    case Disconnect::kFrameTimeout: return "frame_timeout";
  }
  return "unknown";
}

const char* to_string(Refusal reason) {
  switch (reason) {
    case Refusal::kPixelFormat: return "pixel_format";
    case Refusal::kResolution: return "resolution";
    case Refusal::kStride: return "stride";
    case Refusal::kDataSize: return "data_size";
  }
  return "unknown";
}

std::uint64_t ClientStats::refused_total() const {
  std::uint64_t n = 0;
  for (const std::uint64_t r : refused) n += r;
  return n;
}

std::uint64_t ClientStats::disconnects_total() const {
  std::uint64_t n = 0;
  for (const std::uint64_t d : disconnects) n += d;
  return n;
}

bool check_frame(const FrameView& frame, int width, int height, Refusal& why) {
  if (frame.pixel_format != kPixelFormatDepth1Mm) {
    why = Refusal::kPixelFormat;
  } else if (frame.width != width || frame.height != height) {
    why = Refusal::kResolution;
  } else if (frame.stride_bytes <= 0 || frame.stride_bytes < width * kBytesPerPixel) {
    why = Refusal::kStride;
  } else if (frame.data == nullptr ||
             static_cast<std::int64_t>(frame.data_bytes) < static_cast<std::int64_t>(frame.stride_bytes) * height) {
    why = Refusal::kDataSize;
  } else {
    return true;
  }
  return false;
}

void copy_depth(const FrameView& frame, DepthImage& out) {
  const auto* bytes = static_cast<const std::uint8_t*>(frame.data);
  const std::size_t row_bytes = static_cast<std::size_t>(frame.width) * kBytesPerPixel;
  for (int v = 0; v < frame.height; ++v) {
    std::memcpy(out.depth_mm.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(frame.width),
                bytes + static_cast<std::size_t>(v) * static_cast<std::size_t>(frame.stride_bytes), row_bytes);
  }
}

FrameQueue::FrameQueue(std::size_t capacity, std::size_t pixels)
    : pixels_(pixels), slots_(capacity), free_(capacity), ready_(capacity) {
  for (Slot& slot : slots_) {
    slot.image.depth_mm.reserve(pixels_);
    const bool ok = free_.try_push(&slot);
    assert(ok && "as many free places as slots");
    (void)ok;
  }
}

FrameQueue::Slot* FrameQueue::acquire() {
  Slot* slot = nullptr;
  return free_.try_pop(slot) ? slot : nullptr;
}

void FrameQueue::publish(Slot* slot) {
  const bool ok = ready_.try_push(slot);
  assert(ok && "as many ready places as slots");
  (void)ok;
}

FrameQueue::Slot* FrameQueue::front() {
  Slot* const* slot = ready_.front();
  return slot == nullptr ? nullptr : *slot;
}

void FrameQueue::release_front(DepthImage& out) {
  Slot* slot = *ready_.front();
  ready_.pop();
  std::swap(out.depth_mm, slot->image.depth_mm);
  out.stamp_ns = slot->image.stamp_ns;
  out.sequence = slot->image.sequence;
  out.width = slot->image.width;
  out.height = slot->image.height;
  out.intrinsics = slot->image.intrinsics;
  if (slot->image.depth_mm.capacity() < pixels_) slot->image.depth_mm.reserve(pixels_);  // consumer's thread
  const bool ok = free_.try_push(slot);
  assert(ok && "as many free places as slots");
  (void)ok;
}

OpenNiSession::OpenNiSession() {
  std::lock_guard<std::mutex> lock(g_openni_mutex);
  if (g_openni_sessions == 0 && openni::OpenNI::initialize() != openni::STATUS_OK) {
    throw std::runtime_error(std::string("OpenNI2 cannot initialise: ") + openni::OpenNI::getExtendedError());
  }
  if (g_openni_sessions == 0) pin_openni_drivers();
  ++g_openni_sessions;
}

OpenNiSession::~OpenNiSession() {
  std::lock_guard<std::mutex> lock(g_openni_mutex);
  if (--g_openni_sessions == 0) openni::OpenNI::shutdown();
}

struct Client::Impl {
  // Runs on OpenNI's (or its driver's) thread and calls no OpenNI function: it sets a flag and
  // rings the client thread's doorbell.
  struct LostListener final : openni::OpenNI::DeviceDisconnectedListener {
    explicit LostListener(Impl& i) : impl(i) {}
    void onDeviceDisconnected(const openni::DeviceInfo* info) override { impl.on_device_lost(info); }
    Impl& impl;
  };

  Impl(ClientOptions o, LogCallback l)
      : options(std::move(o)), log(std::move(l)),
        queue(options.queue_capacity, static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height)),
        backoff(options.backoff_initial) {}

  ClientOptions options;
  LogCallback log;
  OpenNiSession session;
  FrameQueue queue;
  LostListener lost_listener{*this};
  Doorbell bell;  // the client thread sleeps on it between connections

  // Client thread: every OpenNI call of a connection, and the frame copy.
  OpenNiThread thread;
  openni::Device device;
  openni::VideoStream stream;
  openni::VideoFrameRef frame;
  bool fov_warned = false;
  std::chrono::milliseconds backoff;
  std::string last_logged_failure;
  std::uint64_t refused_logged = 0;
  CameraIntrinsics intrinsics;
  std::uint64_t connection = 0;
  std::int64_t last_index = -1;  // of the connection
  std::uint64_t sequence = 0;
  bool any_frame = false;

  // Set by the owner and the listeners.
  bool started = false;  // owner only
  std::atomic<bool> stopping{false};
  std::atomic<bool> lost{false};
  std::mutex uri_mutex;
  std::string open_uri;  // under uri_mutex: the lost listener compares it

  // Consumer (try_pop).
  OffsetEstimator offset;
  std::uint64_t consumer_connection = 0;
  std::uint64_t last_device_us = 0;
  TimeNs last_lead_ns = 0;

  // Counters, any thread.
  std::atomic<ClientState> state{ClientState::kStopped};
  std::atomic<std::uint64_t> frames{0}, pushed{0}, dropped{0}, connects{0}, reconnects{0}, clock_resets{0};
  std::array<std::atomic<std::uint64_t>, kRefusalCount> refused{};
  std::array<std::atomic<std::uint64_t>, kDisconnectCount> disconnects{};

  void emit(LogLevel level, const std::string& text) {
    if (log) log(level, text);
  }
  void on_device_lost(const openni::DeviceInfo* info);
  void run();
  bool open(std::string& error);
  void take(const openni::VideoFrameRef& f, TimeNs arrival_ns);
  Disconnect stream_until_lost(std::string& error);
  void close();
  void log_refusals();
  std::uint64_t refused_total() const {
    std::uint64_t n = 0;
    for (const auto& r : refused) n += r.load(std::memory_order_relaxed);
    return n;
  }
};

void Client::Impl::on_device_lost(const openni::DeviceInfo* info) {
  if (info == nullptr) return;
  {
    std::lock_guard<std::mutex> lock(uri_mutex);
    if (open_uri.empty() || open_uri != info->getUri()) return;
  }
  lost.store(true, std::memory_order_release);
  bell.ring();
}

void Client::Impl::take(const openni::VideoFrameRef& f, TimeNs arrival_ns) {
  frames.fetch_add(1, std::memory_order_relaxed);
  // The first frame is 0; then the device's frame-index steps, so frames lost before the client
  // read them leave gaps too (a new connection or a restarted counter counts as one step).
  const std::int64_t index = f.getFrameIndex();
  const std::int64_t step = last_index >= 0 ? index - last_index : 1;
  if (any_frame) sequence += (step >= 1 && step <= kMaxIndexGap) ? static_cast<std::uint64_t>(step) : 1u;
  any_frame = true;
  last_index = index;

  FrameView view;
  view.pixel_format = static_cast<int>(f.getVideoMode().getPixelFormat());
  view.width = f.getWidth();
  view.height = f.getHeight();
  view.stride_bytes = f.getStrideInBytes();
  view.data_bytes = f.getDataSize();
  view.data = f.getData();
  Refusal why;
  if (!check_frame(view, options.width, options.height, why)) {
    refused[static_cast<std::size_t>(why)].fetch_add(1, std::memory_order_relaxed);
    return;
  }
  FrameQueue::Slot* slot = queue.acquire();
  if (slot == nullptr) {
    dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  slot->image.depth_mm.resize(static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height));
  copy_depth(view, slot->image);
  slot->image.width = view.width;
  slot->image.height = view.height;
  slot->image.intrinsics = intrinsics;
  slot->image.sequence = sequence;
  slot->image.stamp_ns = 0;
  slot->device_us = f.getTimestamp();
  slot->arrival_ns = arrival_ns;
  slot->connection = connection;
  queue.publish(slot);
  pushed.fetch_add(1, std::memory_order_relaxed);
  if (options.on_frame) options.on_frame();
}

bool Client::Impl::open(std::string& error) {
  std::string uri = options.uri;
  if (uri.empty()) {
    openni::Array<openni::DeviceInfo> devices;
    openni::OpenNI::enumerateDevices(&devices);
    if (devices.getSize() == 0) {
      error = "no OpenNI2 device";
      return false;
    }
    uri = devices[0].getUri();
  }
  if (device.open(uri.c_str()) != openni::STATUS_OK) {
    error = "cannot open " + uri + ": " + openni::OpenNI::getExtendedError();
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(uri_mutex);
    open_uri = device.getDeviceInfo().getUri();
  }
  lost.store(false, std::memory_order_release);
  if (stream.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
    error = uri + " has no depth stream: " + openni::OpenNI::getExtendedError();
    return false;
  }
  openni::VideoMode mode;
  mode.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
  mode.setResolution(options.width, options.height);
  mode.setFps(options.fps);
  if (stream.setVideoMode(mode) != openni::STATUS_OK) {
    // A recording cannot change its mode: it is fine if it already is the one wanted.
    const openni::VideoMode is = stream.getVideoMode();
    if (is.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM || is.getResolutionX() != options.width ||
        is.getResolutionY() != options.height || is.getFps() != options.fps) {
      error = uri + " does not offer depth " + std::to_string(options.width) + "x" + std::to_string(options.height) +
              "@" + std::to_string(options.fps) + " (it is in " + std::to_string(is.getResolutionX()) + "x" +
              std::to_string(is.getResolutionY()) + "@" + std::to_string(is.getFps()) + ")";
      return false;
    }
  }
  if (stream.isPropertySupported(openni::STREAM_PROPERTY_MIRRORING)) stream.setMirroringEnabled(false);
  double hfov = stream.getHorizontalFieldOfView();
  double vfov = stream.getVerticalFieldOfView();
  if (!(hfov > 0.0 && hfov < kPi && vfov > 0.0 && vfov < kPi)) {
    if (!fov_warned) emit(LogLevel::kWarning, "xtion: " + uri + " reports no field of view; using the Xtion's nominal one");
    fov_warned = true;
    hfov = kNominalHfovRad;
    vfov = kNominalVfovRad;
  }
  intrinsics = intrinsics_from_fov(options.width, options.height, hfov, vfov);
  ++connection;
  last_index = -1;
  if (stream.start() != openni::STATUS_OK) {
    error = "cannot start the depth stream of " + uri + ": " + openni::OpenNI::getExtendedError();
    return false;
  }
  char serial[ONI_MAX_STR] = {};
  int size = sizeof serial;
  if (device.getProperty(openni::DEVICE_PROPERTY_SERIAL_NUMBER, serial, &size) != openni::STATUS_OK) {
    std::strcpy(serial, "?");
  }
  serial[sizeof serial - 1] = '\0';
  emit(LogLevel::kInfo, "xtion: streaming depth " + std::to_string(options.width) + "x" +
                            std::to_string(options.height) + "@" + std::to_string(options.fps) + " from " + uri +
                            " (" + device.getDeviceInfo().getName() + ", serial " + serial + ")");
  return true;
}

void Client::Impl::close() {
  frame.release();
  if (stream.isValid()) {
    stream.stop();
    stream.destroy();
  }
  if (device.isValid()) device.close();
  std::lock_guard<std::mutex> lock(uri_mutex);
  open_uri.clear();
}

void Client::Impl::log_refusals() {
  const std::uint64_t total = refused_total();
  if (total == refused_logged) return;
  std::string text = "xtion: refused " + std::to_string(total - refused_logged) + " frame(s); so far";
  for (std::size_t i = 0; i < kRefusalCount; ++i) {
    text += std::string(" ") + to_string(static_cast<Refusal>(i)) + "=" + std::to_string(refused[i].load());
  }
  refused_logged = total;
  emit(LogLevel::kWarning, text);
}

Disconnect Client::Impl::stream_until_lost(std::string& error) {
  const auto timeout = std::chrono::duration_cast<SteadyClock::duration>(options.frame_timeout);
  const int wait_ms = static_cast<int>(std::min<std::chrono::milliseconds>(kTick, options.frame_timeout).count());
  auto last_frame = SteadyClock::now();
  auto next_refusal_log = last_frame;
  openni::VideoStream* streams[] = {&stream};
  for (;;) {
    // Wakes as soon as OpenNI has a frame (OpenNI keeps a stream's newest, so there is at most
    // one to read), else after wait_ms.
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, wait_ms) == openni::STATUS_OK) {
      const TimeNs arrival_ns = realtime_ns();
      if (stream.readFrame(&frame) == openni::STATUS_OK && frame.isValid()) {
        last_frame = SteadyClock::now();
        take(frame, arrival_ns);
      }
      frame.release();
    }
    if (stopping.load(std::memory_order_acquire)) return Disconnect::kDeviceLost;
    if (lost.load(std::memory_order_acquire)) {
      error = "the device was disconnected";
      return Disconnect::kDeviceLost;
    }
    const auto now = SteadyClock::now();
    if (now - last_frame > timeout) {
      error = "no frame for " + std::to_string(options.frame_timeout.count()) + " ms";
      return Disconnect::kFrameTimeout;
    }
    if (now >= next_refusal_log) {
      next_refusal_log = now + kRefusalLogPeriod;
      log_refusals();
    }
  }
}

void Client::Impl::run() {
  bool attempted = false;
  while (!stopping.load(std::memory_order_acquire)) {
    if (attempted) reconnects.fetch_add(1, std::memory_order_relaxed);
    attempted = true;
    state.store(ClientState::kConnecting);
    std::string error;
    Disconnect reason = Disconnect::kOpenFailed;
    bool streamed = false;
    if (open(error)) {
      state.store(ClientState::kStreaming);
      connects.fetch_add(1, std::memory_order_relaxed);
      last_logged_failure.clear();
      const std::uint64_t frames_before = frames.load();
      reason = stream_until_lost(error);
      streamed = frames.load() > frames_before;
    }
    close();
    log_refusals();
    if (stopping.load(std::memory_order_acquire)) break;
    disconnects[static_cast<std::size_t>(reason)].fetch_add(1, std::memory_order_relaxed);
    if (streamed) backoff = options.backoff_initial;
    const std::chrono::milliseconds delay = backoff;
    backoff = std::min(options.backoff_max, backoff * 2);
    state.store(ClientState::kAbsent);
    if (error != last_logged_failure) {
      emit(streamed ? LogLevel::kWarning : LogLevel::kError,
           "xtion: " + error + " (" + to_string(reason) + "); reconnecting in " + std::to_string(delay.count()) + " ms");
      last_logged_failure = error;
    }
    const auto until = SteadyClock::now() + delay;
    while (!stopping.load(std::memory_order_acquire) && SteadyClock::now() < until) {
      bell.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(until - SteadyClock::now()) +
                        std::chrono::milliseconds(1),
                    [&] { return stopping.load(std::memory_order_acquire); });
    }
  }
  state.store(ClientState::kStopped);
}

Client::Client(ClientOptions options, LogCallback log) {
  const bool vga = options.width == 640 && options.height == 480 && options.fps == 30;
  const bool qvga = options.width == 320 && options.height == 240 && options.fps == 60;
  if (!vga && !qvga) {
    throw std::invalid_argument("xtion: depth mode " + std::to_string(options.width) + "x" +
                                std::to_string(options.height) + "@" + std::to_string(options.fps) +
                                " is not one of the Xtion's (640x480@30, 320x240@60)");
  }
  if (options.queue_capacity == 0) throw std::invalid_argument("xtion: queue capacity must be at least 1");
  if (options.frame_timeout.count() <= 0 || options.backoff_initial.count() <= 0 ||
      options.backoff_max < options.backoff_initial) {
    throw std::invalid_argument("xtion: frame timeout and back-off must be positive, backoff_max >= backoff_initial");
  }
  impl_ = std::make_unique<Impl>(std::move(options), std::move(log));
}

Client::~Client() { stop(); }

void Client::start() {
  Impl& m = *impl_;
  if (m.started) return;
  m.started = true;
  openni::OpenNI::addDeviceDisconnectedListener(&m.lost_listener);
  m.thread.start([&m] { m.run(); });
}

void Client::stop() {
  Impl& m = *impl_;
  if (!m.started || m.stopping.exchange(true)) return;
  m.bell.ring();
  m.thread.join();
  openni::OpenNI::removeDeviceDisconnectedListener(&m.lost_listener);
}

ClientStats Client::stats() const {
  const Impl& m = *impl_;
  ClientStats s;
  s.state = m.state.load();
  s.frames = m.frames.load();
  s.pushed = m.pushed.load();
  s.dropped_queue_full = m.dropped.load();
  for (std::size_t i = 0; i < kRefusalCount; ++i) s.refused[i] = m.refused[i].load();
  s.connects = m.connects.load();
  s.reconnects = m.reconnects.load();
  for (std::size_t i = 0; i < kDisconnectCount; ++i) s.disconnects[i] = m.disconnects[i].load();
  s.clock_resets = m.clock_resets.load();
  return s;
}

bool Client::frame_ready() const { return impl_->queue.front() != nullptr; }

bool Client::try_pop(DepthImage& out) {
  Impl& m = *impl_;
  FrameQueue::Slot* slot = m.queue.front();
  if (slot == nullptr) return false;
  const TimeNs lead_ns = m.options.timeline_lead ? std::max<TimeNs>(0, m.options.timeline_lead()) : 0;
  // The device clock is per connection, and a looped recording restarts it. The data timeline
  // the frames join can restart too (its lead jumps: a recording replayed again faster than real
  // time), which the slewing estimator would follow only slowly.
  if (slot->connection != m.consumer_connection || slot->device_us < m.last_device_us ||
      std::abs(lead_ns - m.last_lead_ns) > kNsPerS) {
    if (m.consumer_connection != 0) m.clock_resets.fetch_add(1, std::memory_order_relaxed);
    m.offset.reset();
    m.consumer_connection = slot->connection;
  }
  m.last_device_us = slot->device_us;
  m.last_lead_ns = lead_ns;
  const TimeNs device_ns = static_cast<TimeNs>(slot->device_us) * kNsPerUs;
  slot->image.stamp_ns = device_ns + m.offset.update(device_ns, slot->arrival_ns + lead_ns);
  m.queue.release_front(out);
  return true;
}

}  // namespace motl::xtion
