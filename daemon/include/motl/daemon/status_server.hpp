#pragma once
// A minimal HTTP/1.1 server for the status endpoint (Boost.Beast's parser on an Asio
// io_context): GET /status answers the handler's JSON, GET of a path in `endpoints` that
// endpoint's body (GET /metrics, daemon/include/motl/daemon/metrics.hpp), other paths 404, other
// methods 405, every response closes the connection. One thread runs the io_context. Each client gets one
// deadline for the whole exchange, so a silent or slow client (slowloris) is closed at it; at
// most max_connections are served at once and more are answered 503 at once; a failing accept
// (out of file descriptors) is retried with a back-off from 10 ms to 1 s, never in a tight loop.
//
// With a LiveFeed, GET /live is a server-sent-events stream (README "Live view"): one `data:`
// line of view_frame_json per published frame, serialised once on the server thread for all
// viewers; at most one published frame waits for that thread (a newer one replaces it). Each viewer has a bounded buffer: one frame being written and one waiting; a newer
// frame replaces the waiting one (counted as dropped for that viewer), so a slow browser loses
// frames for itself and never holds up the pipeline or the other viewers. A viewer whose write
// has not finished within stream_write_timeout, or whose connection closes, is cut. At most
// max_viewers streams are open at once (they count among max_connections); more get 503.
//
// Thread-safety: construct, start() and stop() from one thread (the daemon's main thread). The
// handlers run on the server thread and must be safe to call concurrently with the rest of the
// daemon (it reads published snapshots).

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

namespace motl::daemon {

class LiveFeed;

struct StatusServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;  // 0 = a free port; see port()
  std::chrono::milliseconds client_timeout{2000};
  std::size_t max_connections = 32;  // open at once; far below the descriptor limit
  LiveFeed* feed = nullptr;          // GET /live streams its frames; nullptr = no /live
  std::size_t max_viewers = 24;      // /live streams open at once
  std::chrono::milliseconds stream_write_timeout{5000};
};

struct StatusServerStats {
  std::uint64_t requests = 0;       // answered (any status code)
  std::uint64_t refused = 0;        // answered 503: max_connections were open
  std::uint64_t accept_errors = 0;  // failed accepts (each followed by a back-off)
  std::uint64_t timed_out = 0;      // closed at their deadline before a whole request head
  std::size_t connections = 0;      // open now
  std::size_t viewers = 0;          // /live streams open now
  std::uint64_t viewers_total = 0;  // /live streams opened so far
  std::uint64_t viewers_cut = 0;    // closed because a write did not finish in time
  std::uint64_t frames_offered = 0; // frames handed to viewers' buffers (one per viewer)
  std::uint64_t frames_sent = 0;    // frames written to viewers (one per viewer)
  std::uint64_t frames_dropped = 0; // replaced in a slow viewer's buffer before being written
  std::uint64_t frames_superseded = 0;  // published, replaced by a newer one before the server
                                        // thread broadcast it (that thread fell behind)
};

class StatusServer {
 public:
  using Handler = std::function<std::string()>;  // returns the JSON body of GET /status
  // Another path's answer: its content type and the handler returning its body.
  // A handler that takes the query string (after '?', empty when none) is used instead of
  // `handler` when set; it may throw std::out_of_range to answer 404.
  using QueryHandler = std::function<std::string(std::string_view query)>;
  struct Endpoint {
    std::string content_type;
    Handler handler;
    QueryHandler query_handler = nullptr;
  };
  using Endpoints = std::map<std::string, Endpoint>;  // by path, e.g. "/metrics"; "/status" is `handler`

  // Binds and listens; throws std::runtime_error naming the address when that fails.
  StatusServer(StatusServerOptions options, Handler handler, Endpoints endpoints = {});
  ~StatusServer();  // stops
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;

  void start();  // starts the server thread
  void stop();   // closes the listener and joins; idempotent
  std::uint16_t port() const;  // the bound port
  std::uint64_t requests() const;  // answered so far (any status code)
  StatusServerStats stats() const;  // any thread

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::daemon
