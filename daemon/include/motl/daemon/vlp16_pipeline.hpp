#pragma once
// The VLP-16 receive path of motld (ARCHITECTURE.md "Data flow and threads"):
//
//   [receiver thread]  source.read(datagram, 200 ms) -> queue.try_push(datagram)
//                      (a full queue is a counted drop, queue_full; it never blocks)
//   [assembly thread]  queue -> vlp16::Stream::add -> revolutions -> RevolutionSink
//
// The sink is where the next stage (3D detection) plugs in; it runs on the assembly thread and
// must hand the revolution on quickly (e.g. try_push into its own SPSC queue).
//
// Thread-safety: construct, start() and stop() from one thread (the main thread). snapshot(),
// heartbeats and queue depth may be read from any thread: the receiver's counters are atomics,
// the assembly thread publishes copies of its counters under a mutex it holds only to copy, and
// the source's stats() is callable from any thread (DatagramSource contract).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "motl/core/lidar_point.hpp"
#include "motl/daemon/health.hpp"
#include "motl/drivers/datagram.hpp"
#include "motl/drivers/doorbell.hpp"
#include "motl/drivers/spsc_queue.hpp"
#include "motl/drivers/vlp16_stream.hpp"

namespace motl::daemon {

struct Vlp16PipelineOptions {
  std::size_t queue_capacity = 4096;  // datagrams, ≈5 s of single-return data
  std::uint16_t data_port = vlp16::kDefaultDataPort;          // as bound: classifies datagrams
  std::uint16_t position_port = vlp16::kDefaultPositionPort;  // as bound, 0 = none
  double cut_azimuth_deg = 180.0;
  std::chrono::milliseconds read_timeout{200};  // bounds how long stop() waits for the receiver
  // Called on the assembly thread for every data packet assembled, with its host-timeline stamp
  // and its arrival time (the data timeline the other sensors join, PerceptionPipeline).
  std::function<void(TimeNs stamp_ns, TimeNs host_ns)> on_data_packet;
};

// What the pipeline has done so far; a consistent copy.
struct Vlp16Snapshot {
  SourceStats source;               // transport counters (datagrams received, kernel drops, ...)
  std::uint64_t queue_full = 0;     // datagrams dropped because the queue was full
  std::size_t queue_depth = 0;
  std::size_t queue_capacity = 0;
  vlp16::StreamCounters stream;     // as of the assembly thread's last publication
  std::uint64_t flushed_revolutions = 0;  // partial revolution emitted at stop (0 or 1)
  double last_completeness = 0.0;   // of the last completed revolution, [0, 1]
  std::uint32_t last_revolution_points = 0;
  TimeNs last_revolution_end_ns = 0;
  std::string last_error;           // detail of the most recent decode refusal
  bool source_ended = false;        // a file source reached its end
};

class Vlp16Pipeline {
 public:
  using RevolutionSink = std::function<void(Revolution&&)>;

  Vlp16Pipeline(std::unique_ptr<DatagramSource> source, Vlp16PipelineOptions options, RevolutionSink sink = {});
  ~Vlp16Pipeline();  // stops
  Vlp16Pipeline(const Vlp16Pipeline&) = delete;
  Vlp16Pipeline& operator=(const Vlp16Pipeline&) = delete;

  void start();
  // Stops the receiver, lets the assembly thread drain the queue and flush the revolution in
  // progress, joins both. Idempotent.
  void stop();

  Vlp16Snapshot snapshot() const;
  // steady_clock times (ns) of each thread's last loop iteration, for the systemd watchdog: a
  // receiver waiting on a silent sensor still iterates every read_timeout.
  std::int64_t receiver_heartbeat_ns() const { return receiver_heartbeat_ns_.load(std::memory_order_relaxed); }
  std::int64_t assembly_heartbeat_ns() const { return assembly_heartbeat_ns_.load(std::memory_order_relaxed); }
  // The receiver's and the assembly thread's, while they run (none once a recording ended).
  std::vector<ThreadHeartbeat> heartbeats() const;
  // True once both threads have exited (after stop(), or when a file source ended and drained).
  bool finished() const { return assembly_done_.load(std::memory_order_acquire); }

 private:
  void receive_loop();
  void assembly_loop();
  void publish(bool force);

  std::unique_ptr<DatagramSource> source_;
  Vlp16PipelineOptions options_;
  RevolutionSink sink_;
  SpscQueue<Datagram> queue_;
  Doorbell queue_bell_;  // rung by the receiver: wakes the assembly thread

  // Receiver thread writes, anyone reads.
  std::atomic<std::uint64_t> queue_full_{0};
  std::atomic<std::int64_t> receiver_heartbeat_ns_{0};
  std::atomic<bool> source_ended_{false};
  std::atomic<bool> receiver_done_{false};
  // Main thread writes, workers read.
  std::atomic<bool> stop_requested_{false};
  // Assembly thread writes, anyone reads.
  std::atomic<std::int64_t> assembly_heartbeat_ns_{0};
  std::atomic<bool> assembly_done_{false};

  // Owned by the assembly thread.
  vlp16::Stream stream_;
  std::chrono::steady_clock::time_point last_publish_{};
  std::chrono::steady_clock::time_point last_error_log_{};
  std::uint64_t clock_resets_logged_ = 0;
  std::uint64_t errors_since_log_ = 0;
  bool dirty_ = false;  // counters changed since the last publication

  mutable std::mutex published_mutex_;
  Vlp16Snapshot published_;  // the assembly thread's part, guarded by published_mutex_

  std::thread receiver_;
  std::thread assembly_;
};

}  // namespace motl::daemon
