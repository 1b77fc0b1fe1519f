#pragma once
// Transports of the simulated UTM-30LX (scip_server.hpp): a TCP listener like the UTM-30LX-EW
// (one client at a time) or a pseudo-terminal like the USB UTM-30LX's /dev/ttyACM0 (a CDC-ACM
// device: the baud rate means nothing). They only move bytes between the client and a
// ScipResponder and pace the sweeps (one every 25 ms, drift-free on the steady clock).
//
//   tcp:HOST:PORT   listens (port 0 = any free port, see port()). Each client gets a fresh
//                   responder (scanning stopped, laser off); a second client while one is served
//                   is accepted and closed at once, as the single-connection sensor refuses it.
//   pty:PATH        a pty whose slave is symlinked at PATH (raw mode). The sensor keeps its state
//                   while clients open and close the device, and nothing is sent while no one has
//                   it open. unplug() removes the device (master closed, symlink removed: an open
//                   client reads EOF/EIO); replug() brings a new one up at PATH, a freshly powered
//                   sensor (its time stamp restarts at 0). The symlink is removed at stop().
//
// The source keeps turning without a client: next_scan() is called every sweep regardless.
//
// Thread-safety: the server runs on its own thread between start() and stop(); the source is
// called only from that thread. Every public member may be called from any one other thread
// (the owner); the controls are posted to the server thread and take effect within a sweep.

#include <cstdint>
#include <memory>
#include <string>

#include "motl/core/time.hpp"
#include "motl/drivers/scip_codec.hpp"
#include "motl/sim/scip_server.hpp"

namespace motl::sim {

struct ScipServerOptions {
  std::string address = "tcp:127.0.0.1:10940";  // or "pty:/path/ttyACM0"
  ScipFaults faults;                             // applied to each responder
  TimeNs sweep_period_ns = scip::utm30lx::kScanPeriodNs;
  // pty: how long a device dropped by drop_client() or the disconnect fault stays unplugged.
  TimeNs replug_delay_ns = 500 * kNsPerMs;
  std::size_t max_pending_bytes = 256 * 1024;  // unsent output beyond this is dropped (a stuck client)
};

struct ScipServerCounters {
  ResponderCounters responder;     // summed over every responder so far
  std::uint64_t connections = 0;   // TCP clients served
  std::uint64_t refused = 0;       // TCP clients closed because one was being served
  std::uint64_t dropped_clients = 0;  // clients dropped by the server (drop_client, fault, unplug)
  std::uint64_t plugs = 0;         // pty devices brought up
  std::uint64_t bytes_dropped = 0;    // output discarded: no client, or max_pending_bytes passed
  bool client_attached = false;    // a TCP client, or the pty open by someone
  bool plugged = false;            // pty: the device exists
};

class ScipServer {
 public:
  // Binds the port or creates the pty; throws std::runtime_error naming the address when it
  // cannot (port in use, bad address, PATH not writable). Nothing runs before start().
  ScipServer(ScanSource& source, ScipServerOptions options);
  ~ScipServer();  // stop()
  ScipServer(const ScipServer&) = delete;
  ScipServer& operator=(const ScipServer&) = delete;

  void start();
  // Closes the client and the listener or pty, removes the symlink, joins the thread. Idempotent.
  void stop();

  std::uint16_t port() const;              // TCP: the port bound; 0 for a pty
  const std::string& device_path() const;  // pty: PATH; empty for TCP

  // Controls, asynchronous.
  void stall_for(TimeNs duration_ns);  // the sensor sends nothing for this long
  void drop_client();                  // TCP: close the client; pty: unplug, replug after replug_delay_ns
  void unplug();                       // pty only: remove the device until replug()
  void replug();                       // pty only
  void set_malfunction(bool on);       // the laser fails (status 50, BM answers 01) or recovers

  ScipServerCounters counters() const;  // a consistent copy

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::sim
