#pragma once
// Splitting a cluster that holds several people, or a person and the furniture or trolley they
// touch, by head peaks of the cluster's height map (README "3D detection", separated segmentation).
//
// Euclidean clustering joins two bodies whose nearest points are closer than the tolerance
// (0.3 m in the 5–8 m ring): shoulders of people walking side by side, a sitter and the bench, a
// pusher and the trolley handle. What still tells people apart is the top of each body: narrow
// and standing clear of everything around it. The split:
//
//  1. Height map: the maximum z (robot frame) of the cluster's points per cell_m × cell_m xy cell.
//  2. Tops, highest first: from the highest cell not yet taken, the connected cells (8-neighbour)
//     no more than head_drop_m lower form its top. It is a person's top (a head, or at range the
//     one ring that crosses head and shoulders) when it is at least min_head_height_m high, at
//     most max_head_width_m across, touches no higher top (else it is a shoulder or an arm of
//     one) and lies more than separation_m from every top found before. A flat top (a wall or
//     pillar cut by the 2 m height filter, a table, a bench back below min_head_height_m) is
//     wider, lower or touches a higher one, and yields no head.
//  3. Each point goes to the nearest head (centre of its top) in xy when within max_radius_m of
//     it; the rest (bench, trolley, the wall behind) is one remainder part.
//  4. The split is kept only when at least one head's part is human-sized (volume filter); a
//     cluster that is human-sized already with a single head is left whole. Parts of heads that
//     are not human-sized go to the remainder, so no points are lost.
//
// Seated people seen from 10 m show their top at about 1.0 m (the VLP-16's next ring passes
// 0.35 m higher), hence min_head_height_m = 0.9. Beyond about 12 m two people side by side are
// often cut by one ring at the same height and form one wide top: they stay together.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "motl/core/volume_filter.hpp"

namespace motl {

struct PersonSplitOptions {
  float cell_m = 0.1f;              // height-map cell
  float min_head_height_m = 0.9f;   // lowest top of a person (seated, seen from 10 m: ~1.0 m)
  float head_drop_m = 0.1f;         // depth of a top: cells this much lower are outside it
  float max_head_width_m = 0.6f;    // widest top (shoulders cut by one ring at range: ~0.45 m)
  float separation_m = 0.35f;       // two heads are further apart than this
  float max_radius_m = 0.5f;        // a point further from every head belongs to the remainder
  std::uint32_t max_heads = 16;     // more than this: not a group of people, no split
};

// Thread-compatible: owns scratch buffers; use one instance per thread.
class PersonSplitter {
 public:
  explicit PersonSplitter(PersonSplitOptions options = {}) : options_(options) {}

  // Splits the cluster whose robot-frame points are `points_m[0..count)`. `part` is filled
  // with one part number per point and the number of parts is returned: 1 = no split (part is
  // all zero); otherwise parts 0..n-2 are people (human-sized under `volume`) and part n-1 is the
  // remainder, which may be empty.
  std::size_t split(const Eigen::Vector3f* points_m, std::size_t count, const VolumeFilterOptions& volume,
                    std::vector<std::uint32_t>& part);

  // The head peaks (x, y, top z) of the last split() call, for tests and diagnostics.
  const std::vector<Eigen::Vector3f>& heads() const { return heads_; }
  const PersonSplitOptions& options() const { return options_; }

 private:
  void find_heads(const Eigen::Vector3f* points_m, std::size_t count);

  PersonSplitOptions options_;
  std::vector<float> top_;               // height map, row-major, -inf = empty
  std::vector<std::int32_t> owner_;      // per cell: the top that took it, head or not (-1 none)
  std::vector<std::uint32_t> order_;     // candidate cells, highest first
  std::vector<std::uint32_t> stack_;
  std::vector<Eigen::Vector3f> heads_;
  std::vector<Eigen::Vector3f> kept_;    // human-sized heads
  std::vector<Box3> boxes_;
  std::vector<std::uint32_t> count_;
};

}  // namespace motl
