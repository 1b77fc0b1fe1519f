#pragma once
// truth.jsonl: ground truth per VLP-16 revolution, one JSON object a line (FORMATS.md).
//
// A revolution is a full turn cut at azimuth 180° (the driver's default), by the true azimuth of
// each firing sequence's laser 0: a sequence within ~0.005° of the cut may fall on the other side
// in the decoder, which sees the azimuth rounded to 0.01°; use vlp16_hits.bin for exact labels.
// Boxes are given at the revolution's middle time in the world frame and in the sensor frame of
// that time; the point boxes are in the sensor frame of each point's firing, as decoded.

#include <cstdint>
#include <ostream>
#include <vector>

#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {

// Owned by one thread.
class TruthWriter {
 public:
  TruthWriter(const World& world, const Vlp16Renderer& renderer, std::ostream& out);

  void add(const RenderedPacket& packet);
  void finish();  // writes the revolution in progress
  std::uint64_t revolutions() const { return written_; }

 private:
  struct Stats {
    std::uint32_t points = 0;
    Aabb box;
  };
  void open(const SequenceInfo& s);
  void close();

  const World& world_;
  const Vlp16Renderer& renderer_;
  std::ostream& out_;
  bool open_ = false;
  std::uint64_t revolution_ = 0;
  TimeNs start_ns_ = 0;
  TimeNs end_ns_ = 0;
  std::vector<Stats> stats_;           // indexed by object id
  std::vector<std::uint32_t> touched_;  // ids with stats this revolution
  std::uint64_t written_ = 0;
};

}  // namespace motl::sim
