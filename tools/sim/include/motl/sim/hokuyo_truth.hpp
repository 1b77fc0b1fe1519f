#pragma once
// Ground truth of the simulated Hokuyo UTM-30LX (tools/sim/FORMATS.md):
//
// - hokuyo_hits.bin: what every step of every scan hit (object id, class, part), so that a
//   segment of a scan can be labelled exactly (a person's left or right leg, a table leg, ...).
//   All fields little-endian:
//     header, 32 bytes:
//       0  char[8]  magic "MOTLHKHT"
//       8  u32      version (1)
//      12  u32      header size in bytes (32)
//      16  u32      steps per scan (1081)
//      20  u32      reserved (0)
//      24  u64      scans
//     then for every scan, in the order of the scan replies in hokuyo.scip:
//       u32 scan index (0-based), u32 timestamp_ms (the reply's 24-bit stamp, to check the
//       alignment), i64 stamp_ns (sim clock of that stamp), then steps × { u16 object id,
//       u8 object class (ObjectClass), u8 part (Part) }; object 0 for a step without a range.
// - truth.jsonl: one line per scan besides the VLP-16 revolutions, with the legs of every
//   person the scan hit: which steps hit which leg and where the leg crossed the scan plane at
//   the middle step (readers of revolutions skip lines without "revolution"):
//     {"hokuyo_scan":N,"stamp_ns":..,"first_step_ns":..,"timestamp_ms":..,
//      "legs":[{"person":43,"leg":"left","state":"walking","steps":[[500,507]],"returns":8,
//               "world_xy":[x,y],"sensor_xy":[x,y]}, ...]}
//
// Writers and the reader are owned by one thread each. Writers throw std::runtime_error on I/O
// failure.

#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "motl/sim/utm30lx_renderer.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {

inline constexpr char kHokuyoHitsMagic[8] = {'M', 'O', 'T', 'L', 'H', 'K', 'H', 'T'};
inline constexpr std::uint32_t kHokuyoHitsVersion = 1;
inline constexpr std::uint32_t kHokuyoHitsHeaderBytes = 32;

class HokuyoHitsWriter {
 public:
  explicit HokuyoHitsWriter(const std::string& path);
  ~HokuyoHitsWriter();
  HokuyoHitsWriter(const HokuyoHitsWriter&) = delete;
  HokuyoHitsWriter& operator=(const HokuyoHitsWriter&) = delete;

  void add(const RenderedScan& scan);
  void close();  // writes the count into the header; also done by the destructor
  std::uint64_t scans() const { return scans_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t scans_ = 0;
  std::vector<std::uint8_t> buffer_;
};

// Where a person's leg crosses the scan plane and which steps hit it.
struct LegTruth {
  std::uint32_t person = kNoObject;
  Side side = Side::kNone;
  Activity activity = Activity::kStanding;
  std::vector<std::array<std::uint16_t, 2>> steps;  // runs [first, last] of steps on this leg
  std::uint32_t returns = 0;                        // steps with a range on this leg
  Xy world;   // world frame at the scan's middle step
  Xy sensor;  // sensor frame of the middle step (x forward, y left)
};

// The legs of every person `scan` hit (both legs of each, hit or not), positions at the middle
// step. `renderer` gives the sensor pose; the plane height is the sensor's (a level mount).
std::vector<LegTruth> leg_truth(const World& world, const Utm30lxRenderer& renderer, const RenderedScan& scan);

// Writes one truth.jsonl line per scan.
class HokuyoTruthWriter {
 public:
  HokuyoTruthWriter(const World& world, const Utm30lxRenderer& renderer, std::ostream& out);
  void add(const RenderedScan& scan);

 private:
  const World& world_;
  const Utm30lxRenderer& renderer_;
  std::ostream& out_;
};

struct HokuyoScanTruth {
  std::uint32_t index = 0;
  std::uint32_t timestamp_ms = 0;
  TimeNs stamp_ns = 0;
  std::vector<StepHit> steps;  // one per step (1081)
  std::vector<LegTruth> legs;  // from truth.jsonl; empty when the scan hit nobody
};

// Reads a recording's Hokuyo truth scan by scan: hokuyo_hits.bin joined with the scan lines of
// truth.jsonl (by scan index). The constructor throws std::runtime_error naming the file when
// hokuyo_hits.bin is missing or not version 1; truth.jsonl is optional (legs stay empty).
class HokuyoTruthReader {
 public:
  explicit HokuyoTruthReader(const std::string& recording_dir);
  ~HokuyoTruthReader();
  HokuyoTruthReader(const HokuyoTruthReader&) = delete;
  HokuyoTruthReader& operator=(const HokuyoTruthReader&) = delete;

  // False at the end, or at the first truncated or inconsistent record (then error() says so).
  bool next(HokuyoScanTruth& out);
  const std::string& error() const { return error_; }
  std::uint64_t scans() const { return scans_; }  // as the header says
  std::uint32_t steps_per_scan() const { return steps_; }

 private:
  bool fail(const std::string& what);
  bool read_legs(std::uint32_t index, std::vector<LegTruth>& legs);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::ifstream truth_;
  std::string line_;
  bool line_pending_ = false;  // line_ holds a scan line not yet matched
  std::string error_;
  std::uint64_t scans_ = 0;
  std::uint64_t read_ = 0;
  std::uint32_t steps_ = 0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace motl::sim
