#pragma once
// Hokuyo scans with their ground truth, for training and evaluating the leg detector: from a
// recording directory (hokuyo.scip decoded by motld's own hokuyo::Stream, so training sees
// exactly the scans the daemon sees, joined with hokuyo_hits.bin and truth.jsonl) or rendered in
// memory from a scene (tests, benchmarks). tools/sim/FORMATS.md describes the files.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/laser_scan.hpp"
#include "motl/sim/hokuyo_truth.hpp"
#include "motl/sim/utm30lx_renderer.hpp"

namespace motl::tools {

struct LabelledScan {
  LaserScan scan;                   // sensor frame, host timeline
  std::vector<sim::StepHit> hits;   // what each range hit, one per range
  std::vector<sim::LegTruth> legs;  // the legs of every person the scan hit (sensor frame)
};

// Owned by one thread.
class LabelledScanSource {
 public:
  virtual ~LabelledScanSource() = default;
  // The next scan with its truth; false at the end.
  virtual bool next(LabelledScan& out) = 0;
  // Decoded scans that had no truth record (dropped, or truth ended early).
  virtual std::uint64_t unmatched() const { return 0; }
};

// Reads DIR/hokuyo.scip, DIR/hokuyo_hits.bin and DIR/truth.jsonl. A scan is joined with the truth
// record whose first step is nearest in time (within half a scan period). Throws
// std::runtime_error naming the file when one is missing or malformed.
std::unique_ptr<LabelledScanSource> open_hokuyo_recording(const std::string& dir);

// Renders `seconds` of a scene's Hokuyo in memory (the scene's own mount and noise).
std::unique_ptr<LabelledScanSource> render_hokuyo_scene(const std::string& scene_path, std::uint64_t seed,
                                                        double seconds);

}  // namespace motl::tools
