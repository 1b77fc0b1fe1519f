#pragma once
// A minimal HTTP/1.1 server for the status endpoint: GET /status answers the handler's JSON,
// other paths 404, other methods 405, every response closes the connection. One thread runs
// an Asio io_context; each client gets a deadline, so a silent client cannot hold it.
//
// Thread-safety: construct, start() and stop() from one thread (the daemon's main thread). The
// handler runs on the server thread and must be safe to call concurrently with the rest of the
// daemon (it reads published snapshots).

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace motl::daemon {

struct StatusServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;  // 0 = a free port; see port()
  std::chrono::milliseconds client_timeout{2000};
};

class StatusServer {
 public:
  using Handler = std::function<std::string()>;  // returns the JSON body of GET /status

  // Binds and listens; throws std::runtime_error naming the address when that fails.
  StatusServer(StatusServerOptions options, Handler handler);
  ~StatusServer();  // stops
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;

  void start();  // starts the server thread
  void stop();   // closes the listener and joins; idempotent
  std::uint16_t port() const;  // the bound port
  std::uint64_t requests() const;  // answered so far (any status code)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::daemon
