#pragma once
// Live Hokuyo UTM-30LX transport: a serial port (the USB UTM-30LX is a CDC-ACM device,
// /dev/ttyACM0; the baud rate means nothing to it) or a TCP socket (the UTM-30LX-EW,
// 192.168.0.10:10940). It opens the device, does the handshake real clients do, then only moves
// bytes: everything received goes with its host receive time into hokuyo::Stream, and each
// LaserScan is try_push'ed into the owner's bounded SPSC queue (a full queue drops the scan and
// counts it). It reconnects by itself.
//
// Handshake (urg_c and MRPT open a sensor the same way): QT (laser off, scanning stopped; a
// sensor left in time-adjust mode answers 0E and gets TM2 first), SCIP2.0 (00, or 0E from a
// sensor that speaks 2.0 only), PP (the geometry), VV, II, BM (00, or 02 already on; 01 is a
// laser malfunction), then MD or ME with the configured steps, cluster count and interval,
// scanning until QT. Replies that do not answer the command in flight (scans of a previous
// session still arriving) are skipped; their scans are delivered like any other.
//
// Reconnection: on EOF, a read or write error (the device gone), no scan for `scan_timeout`
// (a stalled sensor), `max_consecutive_errors` refused replies in a row, a scan command
// answered with an error status (laser malfunction), or a failed handshake, the client closes
// the device, waits a back-off that starts at `backoff_initial` and doubles up to `backoff_max`
// (back to the start once a connection has streamed), and opens it again. Nothing else waits:
// every wait is an asynchronous operation with a deadline, so stop() returns within one
// dispatch of the client thread, whatever the device does.
//
// Threading: start() runs the client on its own thread until stop(); the client thread is the
// queue's only producer. stats() may be called from any thread: it returns a copy made under a
// mutex, refreshed after every batch of received bytes and at every state change. The log
// callback is called from the client thread, once per state change (a repeated connection
// failure with the same text is not logged again).

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "motl/core/laser_scan.hpp"
#include "motl/drivers/hokuyo_stream.hpp"
#include "motl/drivers/scip_codec.hpp"
#include "motl/drivers/spsc_queue.hpp"

namespace motl::hokuyo {

inline constexpr const char* kDefaultAddress = "tcp:192.168.0.10:10940";

struct ClientOptions {
  std::string address = kDefaultAddress;  // "serial:/dev/ttyACM0" or "tcp:HOST:PORT"
  bool intensity = false;                 // ME (distance + intensity) instead of MD
  std::uint16_t start_step = scip::utm30lx::kFirstStep;
  std::uint16_t end_step = scip::utm30lx::kLastStep;
  std::uint8_t cluster_count = 1;
  std::uint8_t scan_interval = 0;  // sweeps skipped between two scans sent, 0..9
  StreamOptions stream;
  std::chrono::milliseconds connect_timeout{2000};  // TCP connect
  std::chrono::milliseconds reply_timeout{1000};    // each handshake reply
  std::chrono::milliseconds scan_timeout{250};      // streaming: 10 scan periods without a scan
  std::uint32_t max_consecutive_errors = 10;        // refused replies in a row while streaming
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{5000};
  // Called on the client's thread after scans were pushed (e.g. to ring the consumer's
  // doorbell). Must not block.
  std::function<void()> on_scan;
  // How far the data timeline runs ahead of the host clock (>= 0; README "Time"): added to each
  // receive time before the stream maps the sensor clock, so a sensor that joins a replay played
  // faster than real time lands on the timeline the other sensors' data are on, not on the
  // host's. Empty or 0 live. Called on the client's thread; must not block.
  std::function<TimeNs()> timeline_lead;
};

enum class ClientState : std::uint8_t { kStopped, kConnecting, kHandshaking, kStreaming, kBackingOff };
const char* to_string(ClientState state);

// Why a connection (or an attempt) ended.
enum class Disconnect : std::uint8_t {
  kOpenFailed,   // the device could not be opened or connected (absent, refused, timed out)
  kEof,          // the sensor closed the connection
  kIoError,      // a read or write failed (a USB device unplugged reads EIO)
  kHandshake,    // a handshake reply was wrong or did not come
  kScanTimeout,  // streaming, but no scan for scan_timeout
  kErrors,       // max_consecutive_errors refused replies in a row
  kSensorError,  // the scan command was answered with an error status
};
inline constexpr std::size_t kDisconnectCount = 7;
const char* to_string(Disconnect reason);

struct ClientStats {
  ClientState state = ClientState::kStopped;
  std::uint64_t scans = 0;        // decoded by the stream (= pushed + queue_drops)
  std::uint64_t pushed = 0;       // into the queue
  std::uint64_t queue_drops = 0;  // the queue was full
  double scan_rate_hz = 0.0;      // scans decoded over the last second
  std::uint64_t connects = 0;     // connections that completed the handshake
  std::uint64_t reconnects = 0;   // attempts after the first
  std::array<std::uint64_t, kDisconnectCount> disconnects{};  // by Disconnect
  std::uint64_t bytes = 0;
  StreamCounters stream;          // decoder: parser errors by reason, off-timeline, clock resets
  std::optional<scip::VersionInfo> version;  // of the sensor, from the last handshake
  std::string last_error;         // the most recent failure in words
};

enum class LogLevel : std::uint8_t { kInfo, kWarning, kError };
using LogCallback = std::function<void(LogLevel level, const std::string& message)>;

class Client {
 public:
  // Throws std::invalid_argument for an address that is neither serial:PATH nor tcp:HOST:PORT,
  // or scan parameters that do not fit the command (steps > 9999, interval > 9).
  Client(ClientOptions options, SpscQueue<LaserScan>& queue, LogCallback log = {});
  ~Client();  // stop()
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  void start();  // once
  void stop();   // closes the device and joins the thread; idempotent
  ClientStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::hokuyo
