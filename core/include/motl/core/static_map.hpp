#pragma once
// Static structure accumulated over time in the odometry frame (README "3D detection",
// separated segmentation): a 2-D grid of cell_m cells, each holding how long it has been
// occupied ("static evidence", seconds) and the top of what occupied it. Walls, benches, chairs
// and desks stay where they are; people come and go. Points of the revolution that fall in a
// static cell, no higher than its top + height_margin_m, are clustered apart from the others, so
// a sitter is not joined to the bench, nor a person to the wall behind them.
//
// Evidence: a revolution that occupies a cell adds its duration; evidence decays by
// decay_per_s seconds per second (lazily, from the cell's last update), is capped at
// max_evidence_s, and a cell is static from static_after_s on. With the defaults a cell occupied
// in every revolution is static after 5/(1 − 0.3) ≈ 7 s (one occupied less than 30% of the time
// never is), and an object taken away is forgotten within (max − after)/decay ≈ 17 s. The horizon
// is short on purpose: wheel odometry turns the map with its heading error (the simulator's
// 0.002 rad/m bias moves a wall 10 m away by 0.1 m every 5 m driven), so only what was static
// recently lines up with the cells.
//
// People who stay still for minutes: the cells that this revolution's people occupy (human-sized
// clusters with a head, PersonSplitter) are protected (Detector3d passes them to update()): they
// gain no evidence, what they had decays, and their top is not raised. A person who stands or sits still is therefore
// detected as a person every revolution and never becomes static. Someone already seated
// before the robot arrives is absorbed only if no revolution ever cuts them out as human-sized
// for static_after_s; then their points are clustered with the bench's, which is what the
// adaptive clustering did anyway. The choice and its limits: README "3D detection".
//
// The top of a cell follows the highest point of the revolutions that occupy it and falls by
// top_fall_mps when lower ones follow, so one walker passing a bench does not lift the bench to
// head height for long.
//
// The grid is a square of size_m centred on the first pose; when the robot comes within
// size_m/4 of its edge it is re-centred on the robot and cleared. Points outside are never static.
//
// Thread-compatible: owned by the 3D detection thread.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "motl/core/odometry.hpp"
#include "motl/core/time.hpp"

namespace motl {

struct StaticMapOptions {
  float cell_m = 0.1f;
  float size_m = 80.0f;           // side of the square grid (memory: (size/cell)² × 24 bytes)
  float static_after_s = 5.0f;    // occupied this long (net of decay): static
  float max_evidence_s = 10.0f;   // cap
  float decay_per_s = 0.3f;       // evidence lost per second
  float height_margin_m = 0.05f;  // a point up to this much above the cell's top is static
  float top_fall_mps = 0.02f;     // how fast a cell's top sinks to what occupies it now
};

class StaticMap {
 public:
  explicit StaticMap(StaticMapOptions options = {});

  // Marks `is_static[i]` for each point, given its odometry-frame position `odom_xy_m[i]` and
  // its height above the floor `z_m[i]`, from what the map held after the last update().
  // Returns how many are static (none before the first update).
  std::size_t classify(const Eigen::Vector2d* odom_xy_m, const float* z_m, std::size_t count,
                       std::vector<std::uint8_t>& is_static) const;

  // Adds the revolution ending at `stamp_ns` and lasting `duration_s`, the robot at `robot_xy_m`
  // (odometry frame): points with protect[i] != 0 (human-sized clusters) protect their cells
  // instead of adding evidence.
  void update(const Eigen::Vector2d* odom_xy_m, const float* z_m, const std::uint8_t* protect, std::size_t count,
              const Eigen::Vector2d& robot_xy_m, TimeNs stamp_ns, float duration_s);

  // Evidence of the cell holding odometry-frame point (x, y) at `stamp_ns` (0 outside).
  float evidence_s(double x_m, double y_m, TimeNs stamp_ns) const;
  bool is_static_cell(double x_m, double y_m, TimeNs stamp_ns) const {
    return evidence_s(x_m, y_m, stamp_ns) >= options_.static_after_s;
  }
  std::size_t static_cells(TimeNs stamp_ns) const;
  const StaticMapOptions& options() const { return options_; }
  // Forgets everything (a new data timeline): the next update() places the grid afresh.
  void clear() { placed_ = false; }

 private:
  struct Cell {
    float evidence_s = 0.0f;
    float top_m = 0.0f;
    float revolution_top_m = 0.0f;  // highest point of the update in progress
    std::int32_t updated_cs = 0;    // centiseconds since origin_ns_ of the last update (248 days)
    std::uint32_t seen = 0;         // update that last touched it (1-based)
    std::uint8_t protect = 0;       // the update in progress found a person here
  };
  // Cell index of an odometry-frame point, or -1 outside the grid.
  long cell_of(double x_m, double y_m) const;
  float decayed(const Cell& c, TimeNs stamp_ns) const;
  void recentre(const Eigen::Vector2d& robot_xy_m);

  StaticMapOptions options_;
  std::size_t side_ = 0;  // cells per side
  double origin_x_m_ = 0.0, origin_y_m_ = 0.0;  // grid corner, odometry frame
  bool placed_ = false;
  TimeNs origin_ns_ = 0;
  std::int32_t last_update_cs_ = 0;
  std::uint32_t revolution_ = 0;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> touched_;  // cells of the update in progress
};

}  // namespace motl
