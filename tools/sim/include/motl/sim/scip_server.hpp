#pragma once
// The simulated Hokuyo UTM-30LX, protocol side: a pure per-connection SCIP 2.0 responder (command
// bytes in, reply bytes out) with the state machine of a real sensor, fed by a ScanSource that
// renders one sweep every 25 ms. Transports (TCP, pseudo-terminal) are in scip_transport.hpp.
//
// Every reply byte is built by motl::scip's encoder (drivers/scip_encoder.hpp); faults are
// applied to those bytes afterwards.
//
// What the responder does, after Hokuyo C-42-03320B and the UTM-30LX's behaviour:
//   QT       laser off, scanning stopped                          00
//   SCIP2.0  the UTM-30LX speaks SCIP 2.0 only                    0E
//   VV PP II version, parameters, state (scip::utm30lx)           00 + KEY:value lines
//   BM       laser on                                             00, 02 already on, 01 malfunction
//   RS       scanning stopped, laser off, time stamp restarts     00
//   TM0/1/2  time-adjust mode: enter, read the time, leave        00; 02 / 03 / 04 misuse, 01 bad code
//   MD MS ME ssssbbbbccinn[;tag]: acknowledged 00 (laser switched on), then every (i+1)-th sweep a
//            scan: echo with the remaining count (nn−1 ... 0; 00 = until QT), 99b, stamp, data.
//            01–07 bad parameters; a malfunctioning laser answers 50 and stops.
//   GD GS GE ssssbbbbcc[;tag]: the next sweep once, 00; 10 when the laser is off
//   other    0E (command not defined); in time-adjust mode everything but TM is 0E.
// Cluster count c: a value is the minimum distance of its c steps (error codes only when none
// of them is a range), its intensity that of the same step. MS saturates at 4095 mm.
//
// Owned by one thread (thread-compatible). Time is passed in (`now_ns`, any monotonic clock),
// so the responder is deterministic in tests.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "motl/core/time.hpp"
#include "motl/drivers/scip_codec.hpp"

namespace motl::sim {

// One sweep as the sensor measured it.
struct SourceScan {
  std::uint32_t timestamp_ms = 0;          // the sensor's ms counter at the rear of the sweep
  std::vector<std::uint32_t> distance_mm;  // one per step AMIN..AMAX (1081); < DMIN = error code
  std::vector<std::uint32_t> intensity;    // one per step, or empty (ME then sends 0)
};

// Where scans come from: the UTM-30LX renderer, a recording, or a synthetic scene in tests.
// next_scan() is called once per sweep (every 25 ms of sensor time), scanning or not, from the
// server's thread only; the stamps it returns should advance 25 ms a call.
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  virtual void next_scan(SourceScan& out) = 0;
};

// A callable as a ScanSource: `CallbackScanSource source([&](SourceScan& s) { ... });`
class CallbackScanSource final : public ScanSource {
 public:
  explicit CallbackScanSource(std::function<void(SourceScan&)> next) : next_(std::move(next)) {}
  void next_scan(SourceScan& out) override { next_(out); }

 private:
  std::function<void(SourceScan&)> next_;
};

// A room for tests: distance of step s = base_mm + 10·((s + sweep) mod 100), a few steps with
// error codes, intensity = 1000 + s; stamps start at `first_stamp_ms` and advance 25 ms a sweep.
class SyntheticScanSource final : public ScanSource {
 public:
  explicit SyntheticScanSource(std::uint32_t first_stamp_ms = 0, std::uint32_t base_mm = 2000)
      : stamp_ms_(first_stamp_ms), base_mm_(base_mm) {}
  void next_scan(SourceScan& out) override;
  std::uint64_t sweeps() const { return sweeps_; }

 private:
  std::uint32_t stamp_ms_;
  std::uint32_t base_mm_;
  std::uint64_t sweeps_ = 0;
};

// Faults injected into what the sensor sends. Counts are of scans sent (0 = never); "every n"
// faults hit scans n, 2n, 3n, ...
struct ScipFaults {
  std::uint32_t garble_every_scans = 0;    // a data line of the scan gets a control byte
  std::uint32_t bad_sum_every_scans = 0;   // a data line of the scan gets a wrong sum character
  std::uint32_t stall_after_scans = 0;     // then nothing is sent for stall_ns (once)
  TimeNs stall_ns = 0;
  std::uint32_t disconnect_after_scans = 0;   // then the transport drops the client (once)
  std::uint32_t malfunction_after_scans = 0;  // then the laser fails: status 50, BM answers 01
};

struct ResponderCounters {
  std::uint64_t commands = 0;        // command lines received
  std::uint64_t error_replies = 0;   // commands answered with a status other than 00
  std::uint64_t sweeps = 0;          // scans taken from the source
  std::uint64_t scans_sent = 0;      // scan replies sent (faulty ones included)
  std::uint64_t scans_garbled = 0;
  std::uint64_t scans_bad_sum = 0;
  std::uint64_t scans_stalled = 0;   // scan replies withheld during a stall
  std::uint64_t bytes_sent = 0;
};

class ScipResponder {
 public:
  explicit ScipResponder(ScanSource& source, ScipFaults faults = {});

  // Command bytes from the client, in any chunks (lines end with LF, CR or CR LF); the replies
  // are appended to `out`.
  void receive(std::string_view bytes, TimeNs now_ns, std::string& out);
  // One sweep of the mirror ended: takes the next scan from the source and appends the scan
  // reply that is due (MD/MS/ME, GD/GS/GE), if any.
  void sweep(TimeNs now_ns, std::string& out);

  // Controls for the transport and tests.
  void stall_until(TimeNs until_ns) { stall_until_ns_ = until_ns; }
  void set_malfunction(bool on);
  // True once after the disconnect fault fired: the transport drops the client.
  bool take_disconnect();
  // The time stamp restarts at 0 with the next sweep (RS; a power cycle).
  void restart_clock() { restart_clock_ = true; }

  bool laser_on() const { return laser_on_; }
  bool scanning() const { return scan_.has_value(); }
  const ResponderCounters& counters() const { return counters_; }

 private:
  struct ActiveScan {
    scip::ScanRequest request;  // scan_count: remaining, 0 = until QT
    bool infinite = true;
    std::string tag;            // the client's ";string", echoed
    std::uint32_t skipped = 0;  // sweeps since the last scan sent
  };
  struct SingleScan {
    std::string echo;
    scip::ScanType type;
    scip::ScanRequest request;
  };

  void on_command(std::string_view line, TimeNs now_ns, std::string& out);
  void on_scan_command(std::string_view line, std::string& out);
  void on_single_scan_command(std::string_view line, std::string& out);
  void on_time_command(std::string_view line, TimeNs now_ns, std::string& out);
  void reply_status(std::string_view echo, std::string_view status, std::string& out);
  // Values of `request` from the last sweep (cluster minimum, saturated to the width).
  void values(const scip::ScanRequest& request, std::vector<std::uint32_t>& distance_mm,
              std::vector<std::uint32_t>& intensity) const;
  std::uint32_t wire_stamp_ms() const;
  std::uint32_t time_now_ms(TimeNs now_ns) const;
  void apply_faults(std::string& reply);
  void emit(std::string& reply, TimeNs now_ns, std::string& out);

  ScanSource& source_;
  ScipFaults faults_;
  ResponderCounters counters_;
  std::string line_;
  bool after_cr_ = false;
  bool laser_on_ = false;
  bool malfunction_ = false;
  bool time_adjust_ = false;
  std::optional<ActiveScan> scan_;
  std::optional<SingleScan> single_;
  SourceScan last_;
  bool have_sweep_ = false;
  TimeNs last_sweep_ns_ = 0;
  std::uint32_t stamp_base_ms_ = 0;
  bool restart_clock_ = false;
  TimeNs stall_until_ns_ = 0;
  bool stall_fired_ = false;
  bool disconnect_fired_ = false;
  bool disconnect_pending_ = false;
  bool malfunction_fired_ = false;
  std::vector<std::uint32_t> distance_scratch_;
  std::vector<std::uint32_t> intensity_scratch_;
  std::string reply_scratch_;
};

}  // namespace motl::sim
