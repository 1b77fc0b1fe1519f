#include "motl/core/static_map.hpp"

#include <algorithm>
#include <cmath>

namespace motl {

namespace {

constexpr TimeNs kNsPerCs = 10 * kNsPerMs;

}  // namespace

StaticMap::StaticMap(StaticMapOptions options) : options_(options) {
  side_ = static_cast<std::size_t>(std::ceil(options_.size_m / options_.cell_m));
}

long StaticMap::cell_of(double x_m, double y_m) const {
  const double fx = (x_m - origin_x_m_) / options_.cell_m;
  const double fy = (y_m - origin_y_m_) / options_.cell_m;
  if (!(fx >= 0.0 && fy >= 0.0)) return -1;
  const auto ix = static_cast<std::size_t>(fx);
  const auto iy = static_cast<std::size_t>(fy);
  if (ix >= side_ || iy >= side_) return -1;
  return static_cast<long>(iy * side_ + ix);
}

float StaticMap::decayed(const Cell& c, TimeNs stamp_ns) const {
  const double now_cs = static_cast<double>(stamp_ns - origin_ns_) / static_cast<double>(kNsPerCs);
  const double elapsed_s = std::max(0.0, (now_cs - c.updated_cs) / 100.0);
  return std::max(0.0f, c.evidence_s - static_cast<float>(elapsed_s) * options_.decay_per_s);
}

float StaticMap::evidence_s(double x_m, double y_m, TimeNs stamp_ns) const {
  if (!placed_) return 0.0f;
  const long k = cell_of(x_m, y_m);
  return k < 0 ? 0.0f : decayed(cells_[static_cast<std::size_t>(k)], stamp_ns);
}

std::size_t StaticMap::static_cells(TimeNs stamp_ns) const {
  std::size_t n = 0;
  for (const Cell& c : cells_) n += decayed(c, stamp_ns) >= options_.static_after_s;
  return n;
}

void StaticMap::recentre(const Eigen::Vector2d& robot) {
  origin_x_m_ = robot.x() - 0.5 * options_.size_m;
  origin_y_m_ = robot.y() - 0.5 * options_.size_m;
  cells_.assign(side_ * side_, Cell{});
  revolution_ = 0;
}

std::size_t StaticMap::classify(const Eigen::Vector2d* xy, const float* z, std::size_t count,
                                std::vector<std::uint8_t>& is_static) const {
  is_static.assign(count, 0);
  if (!placed_) return 0;
  // The newest update's time stands for this revolution's: one revolution of decay is noise.
  const TimeNs now_ns = origin_ns_ + static_cast<TimeNs>(last_update_cs_) * kNsPerCs;
  std::size_t n = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const long k = cell_of(xy[i].x(), xy[i].y());
    if (k < 0) continue;
    const Cell& cell = cells_[static_cast<std::size_t>(k)];
    if (cell.evidence_s < options_.static_after_s) continue;  // cannot be static after decay
    if (decayed(cell, now_ns) < options_.static_after_s) continue;
    if (z[i] > cell.top_m + options_.height_margin_m) continue;
    is_static[i] = 1;
    ++n;
  }
  return n;
}

void StaticMap::update(const Eigen::Vector2d* xy, const float* z, const std::uint8_t* protect, std::size_t count,
                       const Eigen::Vector2d& robot, TimeNs stamp_ns, float duration_s) {
  if (!placed_) {
    placed_ = true;
    origin_ns_ = stamp_ns;
    recentre(robot);
  } else {
    const double margin = 0.25 * options_.size_m;
    const double size = static_cast<double>(side_) * options_.cell_m;
    if (robot.x() - origin_x_m_ < margin || robot.y() - origin_y_m_ < margin || origin_x_m_ + size - robot.x() < margin ||
        origin_y_m_ + size - robot.y() < margin)
      recentre(robot);
  }
  const auto now_cs = static_cast<std::int32_t>((stamp_ns - origin_ns_) / kNsPerCs);
  last_update_cs_ = now_cs;
  ++revolution_;
  touched_.clear();
  for (std::size_t i = 0; i < count; ++i) {
    const long k = cell_of(xy[i].x(), xy[i].y());
    if (k < 0) continue;
    Cell& cell = cells_[static_cast<std::size_t>(k)];
    if (cell.seen != revolution_) {
      cell.seen = revolution_;
      cell.revolution_top_m = z[i];
      cell.protect = protect != nullptr && protect[i] != 0;
      touched_.push_back(static_cast<std::uint32_t>(k));
    } else {
      cell.revolution_top_m = std::max(cell.revolution_top_m, z[i]);
      cell.protect = cell.protect || (protect != nullptr && protect[i] != 0);
    }
  }
  for (const std::uint32_t k : touched_) {
    Cell& cell = cells_[k];
    const float elapsed_s = static_cast<float>(now_cs - cell.updated_cs) / 100.0f;
    const float before = decayed(cell, stamp_ns);
    cell.updated_cs = now_cs;
    if (cell.protect) {
      // A person is here now. Structure that was static before they came (a bench they sit on)
      // stays static at its own height; anything else gains no evidence and keeps decaying.
      cell.evidence_s = before >= options_.static_after_s ? std::min(options_.max_evidence_s, before + duration_s) : before;
      continue;
    }
    cell.top_m = before > 0.0f ? std::max(cell.revolution_top_m, cell.top_m - options_.top_fall_mps * elapsed_s)
                               : cell.revolution_top_m;
    cell.evidence_s = std::min(options_.max_evidence_s, before + duration_s);
  }
}

}  // namespace motl
