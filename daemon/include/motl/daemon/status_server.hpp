#pragma once
// A minimal HTTP/1.1 server for the status endpoint (Boost.Beast's parser on an Asio
// io_context): GET /status answers the handler's JSON, GET of a path in `endpoints` that
// endpoint's body (GET /metrics, daemon/include/motl/daemon/metrics.hpp), other paths 404, other
// methods 405, every response closes the connection. One thread runs the io_context. Each client gets one
// deadline for the whole exchange, so a silent or slow client (slowloris) is closed at it; at
// most max_connections are served at once and more are answered 503 at once; a failing accept
// (out of file descriptors) is retried with a back-off from 10 ms to 1 s, never in a tight loop.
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

namespace motl::daemon {

struct StatusServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;  // 0 = a free port; see port()
  std::chrono::milliseconds client_timeout{2000};
  std::size_t max_connections = 32;  // open at once; far below the descriptor limit
};

struct StatusServerStats {
  std::uint64_t requests = 0;       // answered (any status code)
  std::uint64_t refused = 0;        // answered 503: max_connections were open
  std::uint64_t accept_errors = 0;  // failed accepts (each followed by a back-off)
  std::uint64_t timed_out = 0;      // closed at their deadline before a whole request head
  std::size_t connections = 0;      // open now
};

class StatusServer {
 public:
  using Handler = std::function<std::string()>;  // returns the JSON body of GET /status
  // Another path's answer: its content type and the handler returning its body.
  struct Endpoint {
    std::string content_type;
    Handler handler;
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
