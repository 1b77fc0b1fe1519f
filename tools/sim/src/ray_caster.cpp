// Per-view culling and ray casting (see world.hpp for the contract).

#include <cmath>

#include "motl/sim/world.hpp"

namespace motl::sim {

RayCaster::RayCaster(const World& world) : world_(world) {}

bool RayCaster::in_wedge(const Aabb& box) const {
  if (wedge_half_rad_ >= kPi) return true;
  // The azimuth span of a convex solid is the span of its corners, unless the sensor is inside
  // its projection, in which case the corners span at least pi and we keep it.
  double first = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner((i & 1) ? box.max.x() : box.min.x(), (i & 2) ? box.max.y() : box.min.y(),
                      (i & 4) ? box.max.z() : box.min.z());
    const Vec3 p = sensor_from_world_ * (corner - origin_);
    if (p.x() * p.x() + p.y() * p.y() < 1e-6) return true;
    const double a = std::atan2(p.y(), p.x());
    if (i == 0) {
      first = a;
      continue;
    }
    const double rel = wrap_pi(a - first);
    lo = std::min(lo, rel);
    hi = std::max(hi, rel);
  }
  if (hi - lo >= kPi) return true;
  const double mid = first + 0.5 * (lo + hi);
  return std::abs(wrap_pi(mid - wedge_centre_rad_)) <= 0.5 * (hi - lo) + wedge_half_rad_;
}

void RayCaster::keep(const Body& body) {
  Candidate c;
  c.bounds = body.bounds;
  c.base = body.primitives.data();
  c.first = 0;
  c.count = static_cast<std::uint32_t>(body.primitives.size());
  c.id = body.id;
  c.object_class = body.object_class;
  candidates_.push_back(c);
}

void RayCaster::prepare(double t_s, const Pose3& sensor, double wedge_centre_rad,
                        double wedge_half_rad) {
  sensor_from_world_ = sensor.rotation.transpose();
  origin_ = sensor.translation;
  wedge_centre_rad_ = wedge_centre_rad;
  wedge_half_rad_ = wedge_half_rad;
  candidates_.clear();
  primitives_.clear();
  for (const Body& b : world_.statics()) {
    if (in_wedge(b.bounds)) keep(b);
  }
  // Dynamic objects: a coarse box from the placement decides whether to pose the full body.
  auto keep_dynamic = [&](std::uint32_t id, ObjectClass cls, std::size_t first) {
    Candidate c;
    c.first = static_cast<std::uint32_t>(first);
    c.count = static_cast<std::uint32_t>(primitives_.size() - first);
    for (std::size_t k = first; k < primitives_.size(); ++k) c.bounds.extend(bounds(primitives_[k]));
    c.id = id;
    c.object_class = cls;
    candidates_.push_back(c);
  };
  const auto& people = world_.people();
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (!world_.person_present(i, t_s)) continue;
    const Placement pl = world_.person_placement(i, t_s);
    const double r = person_reach_m(people[i].body);
    Aabb coarse;
    coarse.extend(Vec3(pl.position.x_m - r, pl.position.y_m - r, 0.0));
    coarse.extend(Vec3(pl.position.x_m + r, pl.position.y_m + r, people[i].body.height_m + 0.05));
    if (!in_wedge(coarse)) continue;
    const std::size_t first = primitives_.size();
    world_.pose_person(i, t_s, primitives_);
    keep_dynamic(people[i].id, ObjectClass::kPerson, first);
  }
  const auto& movers = world_.movers();
  for (std::size_t i = 0; i < movers.size(); ++i) {
    if (!world_.mover_present(i, t_s)) continue;
    const Placement pl = movers[i].timeline.at(t_s);
    const Aabb& lb = movers[i].local_bounds;
    const double r = std::hypot(std::max(-lb.min.x(), lb.max.x()), std::max(-lb.min.y(), lb.max.y()));
    Aabb coarse;
    coarse.extend(Vec3(pl.position.x_m - r, pl.position.y_m - r, lb.min.z()));
    coarse.extend(Vec3(pl.position.x_m + r, pl.position.y_m + r, lb.max.z()));
    if (!in_wedge(coarse)) continue;
    const std::size_t first = primitives_.size();
    world_.pose_mover(i, t_s, primitives_);
    keep_dynamic(movers[i].id, movers[i].object_class, first);
  }
}

Hit RayCaster::cast(const Vec3& o, const Vec3& d, double max_range_m) const {
  Hit hit;
  double best = max_range_m;
  // The floor (z = 0) and the optional ceiling are analytic planes.
  if (d.z() < 0.0) {
    const double t = -o.z() / d.z();
    if (t > 0.0 && t < best) {
      best = t;
      hit.object_id = kFloorId;
      hit.object_class = ObjectClass::kFloor;
      hit.reflectivity = static_cast<float>(world_.scene().floor_reflectivity);
    }
  } else if (d.z() > 0.0 && world_.scene().ceiling_z_m) {
    const double t = (*world_.scene().ceiling_z_m - o.z()) / d.z();
    if (t > 0.0 && t < best) {
      best = t;
      hit.object_id = kCeilingId;
      hit.object_class = ObjectClass::kCeiling;
      hit.reflectivity = static_cast<float>(world_.scene().ceiling_reflectivity);
    }
  }
  const Vec3 inv_d = d.cwiseInverse();
  for (const Candidate& c : candidates_) {
    if (!intersects_aabb(o, inv_d, c.bounds, best)) continue;
    const Primitive* prims = (c.base != nullptr ? c.base : primitives_.data()) + c.first;
    for (std::uint32_t k = 0; k < c.count; ++k) {
      double t = 0.0;
      if (intersect(prims[k], o, d, best, t)) {
        best = t;
        hit.object_id = c.id;
        hit.object_class = c.object_class;
        hit.reflectivity = prims[k].reflectivity;
        hit.part = prims[k].part;
      }
    }
  }
  if (hit.object_id != kNoObject) hit.range_m = best;
  return hit;
}

}  // namespace motl::sim
