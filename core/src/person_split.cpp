#include "motl/core/person_split.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motl {

namespace {

constexpr float kEmpty = -std::numeric_limits<float>::infinity();
// A cluster whose footprint needs more cells than this is a wall or a room, not a group.
constexpr std::size_t kMaxCells = 1u << 18;

}  // namespace

void PersonSplitter::find_heads(const Eigen::Vector3f* p, std::size_t count) {
  heads_.clear();
  float min_x = p[0].x(), min_y = p[0].y(), max_x = min_x, max_y = min_y, max_z = p[0].z();
  for (std::size_t i = 1; i < count; ++i) {
    min_x = std::min(min_x, p[i].x());
    min_y = std::min(min_y, p[i].y());
    max_x = std::max(max_x, p[i].x());
    max_y = std::max(max_y, p[i].y());
    max_z = std::max(max_z, p[i].z());
  }
  if (max_z < options_.min_head_height_m) return;
  const float inv = 1.0f / options_.cell_m;
  const auto nx = static_cast<std::size_t>((max_x - min_x) * inv) + 1;
  const auto ny = static_cast<std::size_t>((max_y - min_y) * inv) + 1;
  if (nx * ny > kMaxCells) return;
  top_.assign(nx * ny, kEmpty);
  for (std::size_t i = 0; i < count; ++i) {
    const auto ix = std::min(nx - 1, static_cast<std::size_t>((p[i].x() - min_x) * inv));
    const auto iy = std::min(ny - 1, static_cast<std::size_t>((p[i].y() - min_y) * inv));
    float& t = top_[iy * nx + ix];
    t = std::max(t, p[i].z());
  }
  // Candidates, highest first (ties by cell index, so the result does not depend on the sort).
  order_.clear();
  for (std::size_t c = 0; c < top_.size(); ++c) {
    if (top_[c] >= options_.min_head_height_m) order_.push_back(static_cast<std::uint32_t>(c));
  }
  std::sort(order_.begin(), order_.end(),
            [this](std::uint32_t a, std::uint32_t b) { return top_[a] > top_[b] || (top_[a] == top_[b] && a < b); });
  owner_.assign(top_.size(), -1);
  const float max_width = options_.max_head_width_m + 0.5f * options_.cell_m;
  const float sep_sq = options_.separation_m * options_.separation_m;
  std::int32_t tops = 0;
  for (const std::uint32_t seed : order_) {
    if (owner_[seed] != -1) continue;
    // Its top: connected cells within head_drop_m of the seed, not taken yet.
    const float floor_z = top_[seed] - options_.head_drop_m;
    const std::int32_t id = tops++;
    bool touches_higher = false;
    float lo_x = 1e30f, hi_x = -1e30f, lo_y = 1e30f, hi_y = -1e30f, sum_x = 0.0f, sum_y = 0.0f;
    std::size_t cells = 0;
    stack_.assign(1, seed);
    owner_[seed] = id;
    while (!stack_.empty()) {
      const std::uint32_t c = stack_.back();
      stack_.pop_back();
      const auto cx = static_cast<long>(c % nx), cy = static_cast<long>(c / nx);
      const float x = min_x + (static_cast<float>(cx) + 0.5f) * options_.cell_m;
      const float y = min_y + (static_cast<float>(cy) + 0.5f) * options_.cell_m;
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
      sum_x += x, sum_y += y, ++cells;
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dx = -1; dx <= 1; ++dx) {
          const long xx = cx + dx, yy = cy + dy;
          if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= static_cast<long>(nx) || yy >= static_cast<long>(ny))
            continue;
          const auto n = static_cast<std::size_t>(yy) * nx + static_cast<std::size_t>(xx);
          if (owner_[n] == id) continue;
          if (owner_[n] != -1) {  // another top, found earlier: higher
            if (top_[n] >= floor_z) touches_higher = true;
            continue;
          }
          if (top_[n] < floor_z) continue;
          owner_[n] = id;
          stack_.push_back(static_cast<std::uint32_t>(n));
        }
      }
    }
    if (touches_higher || hi_x - lo_x > max_width || hi_y - lo_y > max_width) continue;
    const Eigen::Vector3f head(sum_x / static_cast<float>(cells), sum_y / static_cast<float>(cells), top_[seed]);
    bool apart = true;
    for (const Eigen::Vector3f& h : heads_) apart = apart && (h - head).head<2>().squaredNorm() > sep_sq;
    if (!apart) continue;
    heads_.push_back(head);
    if (heads_.size() > options_.max_heads) return;
  }
}

std::size_t PersonSplitter::split(const Eigen::Vector3f* p, std::size_t count, const VolumeFilterOptions& volume,
                                  std::vector<std::uint32_t>& part) {
  part.assign(count, 0);
  heads_.clear();
  if (count == 0) return 1;
  find_heads(p, count);
  if (heads_.empty() || heads_.size() > options_.max_heads) return 1;
  if (heads_.size() == 1 && is_human_sized(bounding_box(p, count), volume)) return 1;

  // Nearest head in xy within max_radius_m; the remainder is heads_.size().
  const auto rest = static_cast<std::uint32_t>(heads_.size());
  const float max_sq = options_.max_radius_m * options_.max_radius_m;
  for (std::size_t i = 0; i < count; ++i) {
    float best = max_sq;
    std::uint32_t label = rest;
    for (std::uint32_t h = 0; h < rest; ++h) {
      const float dx = p[i].x() - heads_[h].x();
      const float dy = p[i].y() - heads_[h].y();
      const float d_sq = dx * dx + dy * dy;
      if (d_sq <= best) {
        if (d_sq < best || label == rest) label = h;
        best = d_sq;
      }
    }
    part[i] = label;
  }
  // Boxes of the heads' parts; only human-sized ones are kept as people.
  boxes_.assign(rest, Box3{});
  count_.assign(rest, 0);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t h = part[i];
    if (h == rest) continue;
    Box3& b = boxes_[h];
    if (count_[h]++ == 0) {
      b.min_m = b.max_m = p[i];
    } else {
      b.min_m = b.min_m.cwiseMin(p[i]);
      b.max_m = b.max_m.cwiseMax(p[i]);
    }
  }
  std::vector<std::uint32_t>& renumber = count_;  // reused: head -> new part
  std::uint32_t people = 0;
  for (std::uint32_t h = 0; h < rest; ++h) {
    renumber[h] = count_[h] > 0 && is_human_sized(boxes_[h], volume) ? people++ : rest;
  }
  if (people == 0) {
    part.assign(count, 0);
    return 1;
  }
  for (std::size_t i = 0; i < count; ++i) part[i] = part[i] == rest ? people : renumber[part[i]];
  for (std::size_t i = 0; i < count; ++i) {
    if (part[i] == rest) part[i] = people;  // heads that were not kept
  }
  return people + 1;
}

}  // namespace motl
