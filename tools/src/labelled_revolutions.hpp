#pragma once
// Revolutions with the ground truth of every point: what each return hit, from a recording
// directory (vlp16.pcap + vlp16_hits.bin, read in lockstep, streaming) or rendered in memory
// from a scene. The decoding is motld's own (vlp16::Stream), so evaluation and benchmarks see
// exactly the points the daemon sees.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/lidar_point.hpp"
#include "motl/sim/object_class.hpp"

namespace motl::tools {

struct LabelledRevolution {
  Revolution revolution;
  std::vector<std::uint32_t> object_id;         // per point, sim::kNoObject for none
  std::vector<sim::ObjectClass> object_class;   // per point
  bool labelled() const { return !revolution.points.empty() && object_id.size() == revolution.points.size(); }
};

// Owned by one thread.
class LabelledRevolutionSource {
 public:
  virtual ~LabelledRevolutionSource() = default;
  // The next completed revolution; false at the end (the partial last revolution is dropped).
  virtual bool next(LabelledRevolution& out) = 0;
};

// Reads DIR/vlp16.pcap and DIR/vlp16_hits.bin. Throws std::runtime_error naming the file when
// either is malformed, or when the two disagree (laser ids must match point by point). Without
// a hits file (a real capture) the revolutions come unlabelled, unless `require_hits`. A
// directory with no vlp16.pcap but a revolutions.bin (points imported from a bag) is read from
// that, unlabelled.
std::unique_ptr<LabelledRevolutionSource> open_recording(const std::string& dir, bool require_hits = true);

// Renders `seconds` of a scene in memory (no files).
std::unique_ptr<LabelledRevolutionSource> render_scene(const std::string& scene_path, std::uint64_t seed,
                                                       double seconds);

// The scenes folder of the source tree or of an installation.
std::string default_scene_path(const std::string& name);

}  // namespace motl::tools
