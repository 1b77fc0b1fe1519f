#pragma once
// The simulated Xtion PRO LIVE's transport: a Unix-socket server for the OpenNI2 driver plugin
// (tools/sim/openni/), which makes libOpenNI2 list it as the device
// "motl-sim://xtion<socket_path>". Each client gets the hello (mode, fields of view, serial), then
// the depth frames the owner sends, with the owner's device timestamps and a frame index that
// counts every frame offered, sent or not (xtion_wire.hpp).
//
// Pacing:
//   kLive      send() never blocks, like a camera that does not wait for its host: a frame that
//              cannot be queued whole behind the previous one is dropped (frames_dropped). A frame
//              is never cut: one being written when the socket buffer fills is finished by the
//              server's thread as the client reads.
//   kLossless  send() returns once the client has read the whole frame (the socket's unread
//              bytes, SIOCOUTQ, are 0), or false after lossless_timeout_ns: for recording.
//
// Faults, for tests: send_malformed() sends a frame the client must refuse; drop_client()
// closes the connection (a cable pulled and put back at once); unplug() also removes the socket
// for a while (the device is gone: the plugin reports it disconnected, and connecting fails)
// and brings it back.
//
// One client at a time: a connection while one is served is accepted and closed at once (refused).
// The socket path is created at construction (a stale socket left there is removed first) and
// removed at destruction.
//
// Thread-safety: the server's thread accepts clients and finishes pending writes; every public
// member may be called from any thread (they lock one mutex). send() and send_malformed() are
// meant for one producer thread.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "motl/core/depth_image.hpp"
#include "motl/core/time.hpp"
#include "motl/sim/xtion_wire.hpp"

namespace motl::sim {

enum class XtionPacing : std::uint8_t { kLive, kLossless };

// Frames an OpenNI client must refuse (the plugin passes them on as they are).
enum class XtionFault : std::uint8_t {
  kShortPayload,      // the header's geometry, half the payload
  kWrongResolution,   // a frame of half the width and height (another mode's size)
  kWrongPixelFormat,  // GRAY16 instead of DEPTH_1_MM
  kZeroStride,        // stride 0
};
const char* to_string(XtionFault fault);

struct XtionServerOptions {
  std::string socket_path;  // at most 107 bytes (sockaddr_un)
  xtion_wire::Hello hello;  // the camera's mode, fields of view and serial
  XtionPacing pacing = XtionPacing::kLive;
  TimeNs lossless_timeout_ns = 10 * kNsPerS;
};

struct XtionServerCounters {
  std::uint64_t connections = 0;       // clients served
  std::uint64_t refused = 0;           // clients closed because one was being served
  std::uint64_t frames_sent = 0;       // written whole (malformed ones included)
  std::uint64_t frames_dropped = 0;    // live: the previous frame was still being written
  std::uint64_t frames_no_client = 0;  // offered while no client was connected
  std::uint64_t malformed_sent = 0;
  std::uint64_t dropped_clients = 0;   // by drop_client(), unplug() or a write error
  std::uint64_t unplugs = 0;
  bool client_attached = false;
  bool plugged = false;                // the socket exists
};

class XtionServer {
 public:
  // Binds and listens on options.socket_path; throws std::runtime_error naming the path when it
  // cannot (too long, a non-socket file there, directory not writable).
  explicit XtionServer(XtionServerOptions options);
  ~XtionServer();  // closes the client, removes the socket, joins the thread
  XtionServer(const XtionServer&) = delete;
  XtionServer& operator=(const XtionServer&) = delete;

  // Sends `image` (its depth_mm, width and height; stamp and intrinsics are not sent) with the
  // camera's timestamp. True if the frame was written (live) or read by the client (lossless).
  // Throws std::invalid_argument for an image whose pixel count is not width·height or that
  // does not fit xtion_wire::kMaxPayloadBytes.
  bool send(const DepthImage& image, std::uint64_t device_timestamp_us);
  bool send_malformed(const DepthImage& image, std::uint64_t device_timestamp_us, XtionFault fault);

  void drop_client();
  // Drops the client, removes the socket and refuses connections for `duration_ns` (the socket
  // comes back after it).
  void unplug(TimeNs duration_ns);

  // Waits until a client is connected (true) or `timeout` passed (false).
  bool wait_for_client(std::chrono::milliseconds timeout) const;
  XtionServerCounters counters() const;
  const std::string& socket_path() const;
  // The URI under which the plugin lists this server: "motl-sim://xtion" + socket_path().
  std::string uri() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::sim
