// The simulated Xtion's Unix-socket server: accept loop and pending-write pump on its own thread,
// frames encoded by the owner's send() (xtion_wire.hpp).

#include "motl/sim/xtion_server.hpp"

#include <fcntl.h>
#include <linux/sockios.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace motl::sim {

namespace wire = xtion_wire;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr int kListenBacklog = 4;
constexpr auto kIdlePoll = std::chrono::milliseconds(100);  // bounds a wait for the replug time
constexpr auto kDrainPoll = std::chrono::milliseconds(1);   // lossless: re-read SIOCOUTQ

std::string errno_text() { return std::strerror(errno); }

}  // namespace

const char* to_string(XtionFault fault) {
  switch (fault) {
    case XtionFault::kShortPayload: return "short_payload";
    case XtionFault::kWrongResolution: return "wrong_resolution";
    case XtionFault::kWrongPixelFormat: return "wrong_pixel_format";
    case XtionFault::kZeroStride: return "zero_stride";
  }
  return "unknown";
}

struct XtionServer::Impl {
  explicit Impl(XtionServerOptions o) : options(std::move(o)) {}

  XtionServerOptions options;
  mutable std::mutex mutex;
  mutable std::condition_variable cv;  // client attached or gone, output drained
  int listen_fd = -1;
  int client_fd = -1;
  int wake[2] = {-1, -1};
  std::vector<std::uint8_t> out;  // the message being written; empty = nothing pending
  std::size_t out_sent = 0;
  SteadyClock::time_point replug_at{};
  std::uint32_t next_index = 0;
  bool stopping = false;
  XtionServerCounters counters;
  std::thread thread;

  void listen_now();  // throws std::runtime_error
  void close_client();
  void flush();
  void notify_thread() const {
    const char byte = 1;
    [[maybe_unused]] const ssize_t r = ::write(wake[1], &byte, 1);
  }
  void run();
  bool offer(const DepthImage& image, std::uint64_t timestamp_us, const XtionFault* fault);
  void encode(const DepthImage& image, std::uint32_t index, std::uint64_t timestamp_us, const XtionFault* fault);
};

void XtionServer::Impl::listen_now() {
  const std::string& path = options.socket_path;
  sockaddr_un address{};
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    throw std::runtime_error("xtion server: socket path '" + path + "' is empty or longer than " +
                             std::to_string(sizeof address.sun_path - 1) + " bytes");
  }
  struct stat st{};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw std::runtime_error("xtion server: " + path + " exists and is not a socket");
    ::unlink(path.c_str());  // stale, from a server that did not remove it
  }
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.data(), path.size());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw std::runtime_error("xtion server: socket: " + errno_text());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(fd, kListenBacklog) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    throw std::runtime_error("xtion server: cannot listen on " + path + ": " + why);
  }
  listen_fd = fd;
  counters.plugged = true;
}

void XtionServer::Impl::close_client() {
  if (client_fd < 0) return;
  ::close(client_fd);
  client_fd = -1;
  out.clear();
  out_sent = 0;
  counters.client_attached = false;
  cv.notify_all();
}

void XtionServer::Impl::flush() {
  while (client_fd >= 0 && out_sent < out.size()) {
    const ssize_t n = ::send(client_fd, out.data() + out_sent, out.size() - out_sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return;
      ++counters.dropped_clients;  // the client went away (EPIPE, ECONNRESET)
      close_client();
      return;
    }
    out_sent += static_cast<std::size_t>(n);
  }
  if (out_sent == out.size() && !out.empty()) {
    out.clear();
    out_sent = 0;
    cv.notify_all();
  }
}

void XtionServer::Impl::run() {
  std::unique_lock<std::mutex> lock(mutex);
  std::uint8_t scratch[256];
  while (!stopping) {
    pollfd fds[3];
    nfds_t n = 0;
    fds[n++] = {wake[0], POLLIN, 0};
    const int listening = listen_fd;
    const int client = client_fd;
    if (listening >= 0) fds[n++] = {listening, POLLIN, 0};
    if (client >= 0) fds[n++] = {client, static_cast<short>(POLLIN | (out.empty() ? 0 : POLLOUT)), 0};
    lock.unlock();
    ::poll(fds, n, static_cast<int>(kIdlePoll.count()));
    lock.lock();
    while (::read(wake[0], scratch, sizeof scratch) > 0) {
    }
    for (nfds_t i = 1; i < n; ++i) {
      // Act only on descriptors still in use: the owner may have closed one meanwhile.
      if (fds[i].fd == client_fd && client_fd >= 0) {
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) {
          // The plugin never writes: readable means it closed (or misbehaves; its bytes are ignored).
          const ssize_t r = ::recv(client_fd, scratch, sizeof scratch, MSG_DONTWAIT);
          if (r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) close_client();
        }
        if (client_fd >= 0 && (fds[i].revents & POLLOUT)) flush();
      }
    }
    for (nfds_t i = 1; i < n; ++i) {
      if (fds[i].fd != listen_fd || listen_fd < 0 || !(fds[i].revents & POLLIN)) continue;
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) continue;
      if (client_fd >= 0) {
        ::close(fd);
        ++counters.refused;
        continue;
      }
      client_fd = fd;
      ++counters.connections;
      counters.client_attached = true;
      out.resize(wire::kHelloBytes);
      out_sent = 0;
      wire::encode_hello(options.hello, out.data());
      flush();
      cv.notify_all();
    }
    if (!counters.plugged && SteadyClock::now() >= replug_at) {
      try {
        listen_now();
      } catch (const std::runtime_error&) {
        replug_at = SteadyClock::now() + kIdlePoll;  // the directory is gone or busy: try again
      }
    }
  }
}

void XtionServer::Impl::encode(const DepthImage& image, std::uint32_t index, std::uint64_t timestamp_us,
                               const XtionFault* fault) {
  const auto width = static_cast<std::uint32_t>(image.width);
  const auto height = static_cast<std::uint32_t>(image.height);
  wire::FrameHeader h = wire::depth_frame_header(index, timestamp_us, width, height);
  std::size_t pixels = image.depth_mm.size();
  if (fault != nullptr) {
    switch (*fault) {
      case XtionFault::kShortPayload:
        h.payload_bytes /= 2;
        pixels /= 2;
        break;
      case XtionFault::kWrongResolution:
        h = wire::depth_frame_header(index, timestamp_us, width / 2, height / 2);
        pixels = static_cast<std::size_t>(h.width_px) * h.height_px;
        break;
      case XtionFault::kWrongPixelFormat: h.pixel_format = wire::kPixelFormatGray16; break;
      case XtionFault::kZeroStride: h.stride_bytes = 0; break;
    }
  }
  out.resize(wire::kFrameHeaderBytes + h.payload_bytes);
  out_sent = 0;
  wire::encode_frame_header(h, out.data());
  std::memcpy(out.data() + wire::kFrameHeaderBytes, image.depth_mm.data(),
              std::min<std::size_t>(h.payload_bytes, pixels * wire::kBytesPerDepthPixel));
}

bool XtionServer::Impl::offer(const DepthImage& image, std::uint64_t timestamp_us, const XtionFault* fault) {
  if (image.width <= 0 || image.height <= 0 ||
      image.depth_mm.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) ||
      image.depth_mm.size() * wire::kBytesPerDepthPixel > wire::kMaxPayloadBytes ||
      static_cast<std::uint32_t>(image.width) > wire::kMaxWidthPx ||
      static_cast<std::uint32_t>(image.height) > wire::kMaxHeightPx) {
    throw std::invalid_argument("xtion server: a frame of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " with " + std::to_string(image.depth_mm.size()) +
                                " pixels cannot be sent");
  }
  std::unique_lock<std::mutex> lock(mutex);
  const std::uint32_t index = next_index++;
  const bool lossless = options.pacing == XtionPacing::kLossless;
  const auto deadline = SteadyClock::now() + std::chrono::nanoseconds(options.lossless_timeout_ns);
  flush();
  if (lossless) {
    // The previous frame is still on its way only if it timed out; wait for it once more.
    cv.wait_until(lock, deadline, [&] { return stopping || client_fd < 0 || out.empty(); });
  }
  if (client_fd < 0) {
    ++counters.frames_no_client;
    return false;
  }
  if (!out.empty()) {
    ++counters.frames_dropped;
    return false;
  }
  encode(image, index, timestamp_us, fault);
  flush();
  notify_thread();  // it writes the rest as the client reads
  if (lossless) {
    const int fd = client_fd;
    cv.wait_until(lock, deadline, [&] { return stopping || client_fd != fd || out.empty(); });
    // Written is not read: wait until nothing of it is left in the socket.
    for (;;) {
      if (client_fd != fd || !out.empty()) {
        if (client_fd == fd) ++counters.frames_dropped;  // timed out
        return false;
      }
      int unread = 0;
      if (::ioctl(fd, SIOCOUTQ, &unread) != 0 || unread == 0) break;
      if (SteadyClock::now() >= deadline) {
        ++counters.frames_dropped;
        return false;
      }
      cv.wait_for(lock, kDrainPoll);
    }
  }
  ++counters.frames_sent;
  if (fault != nullptr) ++counters.malformed_sent;
  return true;
}

XtionServer::XtionServer(XtionServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& m = *impl_;
  if (::pipe2(m.wake, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("xtion server: pipe: " + errno_text());
  try {
    m.listen_now();
  } catch (...) {
    ::close(m.wake[0]);
    ::close(m.wake[1]);
    throw;
  }
  m.thread = std::thread([&m] { m.run(); });
}

XtionServer::~XtionServer() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.stopping = true;
    m.cv.notify_all();
  }
  m.notify_thread();
  m.thread.join();
  m.close_client();
  if (m.listen_fd >= 0) {
    ::close(m.listen_fd);
    ::unlink(m.options.socket_path.c_str());
  }
  ::close(m.wake[0]);
  ::close(m.wake[1]);
}

bool XtionServer::send(const DepthImage& image, std::uint64_t device_timestamp_us) {
  return impl_->offer(image, device_timestamp_us, nullptr);
}

bool XtionServer::send_malformed(const DepthImage& image, std::uint64_t device_timestamp_us, XtionFault fault) {
  return impl_->offer(image, device_timestamp_us, &fault);
}

void XtionServer::drop_client() {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (m.client_fd >= 0) ++m.counters.dropped_clients;
  m.close_client();
  m.notify_thread();
}

void XtionServer::unplug(TimeNs duration_ns) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (m.client_fd >= 0) ++m.counters.dropped_clients;
  m.close_client();
  if (m.listen_fd >= 0) {
    ::close(m.listen_fd);
    m.listen_fd = -1;
    ::unlink(m.options.socket_path.c_str());
  }
  m.counters.plugged = false;
  ++m.counters.unplugs;
  m.replug_at = SteadyClock::now() + std::chrono::nanoseconds(std::max<TimeNs>(0, duration_ns));
  m.notify_thread();
}

bool XtionServer::wait_for_client(std::chrono::milliseconds timeout) const {
  const Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  return m.cv.wait_for(lock, timeout, [&] { return m.client_fd >= 0; });
}

XtionServerCounters XtionServer::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

const std::string& XtionServer::socket_path() const { return impl_->options.socket_path; }

std::string XtionServer::uri() const { return "motl-sim://xtion" + impl_->options.socket_path; }

}  // namespace motl::sim
