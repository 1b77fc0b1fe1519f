#include "motl/sim/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace motl::sim {
namespace {

// World vector into the primitive's yawed frame.
inline Vec3 to_local(const Primitive& p, const Vec3& v) {
  return {p.cos_yaw * v.x() + p.sin_yaw * v.y(), -p.sin_yaw * v.x() + p.cos_yaw * v.y(), v.z()};
}

inline bool accept(double candidate, double t_max, double& t) {
  if (candidate > 0.0 && candidate < t_max) {
    t = candidate;
    return true;
  }
  return false;
}

bool intersect_sphere(const Vec3& c, double r, const Vec3& o, const Vec3& d, double t_max,
                      double& t) {
  const Vec3 oc = o - c;
  const double b = oc.dot(d);
  const double disc = b * b - (oc.squaredNorm() - r * r);
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  if (accept(-b - s, t_max, t)) return true;
  return accept(-b + s, t_max, t);
}

// Capsule after Quilez ("ray-capsule intersection"): the infinite cylinder first, then the cap
// sphere on the side where the cylinder hit falls outside the segment.
bool intersect_capsule(const Primitive& p, const Vec3& o, const Vec3& d, double t_max,
                       double& t) {
  const Vec3 ba = p.b - p.a;
  const Vec3 oa = o - p.a;
  const double baba = ba.squaredNorm();
  const double bard = ba.dot(d);
  const double baoa = ba.dot(oa);
  const double qa = baba - bard * bard;
  const double r = p.radius_m;
  if (qa < 1e-12 * baba) {  // ray parallel to the axis: only the caps can be hit first
    double t_a = t_max;
    double t_b = t_max;
    const bool hit_a = intersect_sphere(p.a, r, o, d, t_max, t_a);
    const bool hit_b = intersect_sphere(p.b, r, o, d, t_max, t_b);
    if (!hit_a && !hit_b) return false;
    t = std::min(hit_a ? t_a : t_max, hit_b ? t_b : t_max);
    return true;
  }
  const double qb = baba * d.dot(oa) - baoa * bard;
  const double qc = baba * oa.squaredNorm() - baoa * baoa - r * r * baba;
  const double h = qb * qb - qa * qc;
  if (h < 0.0) return false;
  const double tc = (-qb - std::sqrt(h)) / qa;
  const double y = baoa + tc * bard;
  if (y > 0.0 && y < baba) return accept(tc, t_max, t);
  return intersect_sphere(y <= 0.0 ? p.a : p.b, r, o, d, t_max, t);
}

bool intersect_box(const Primitive& p, const Vec3& o, const Vec3& d, double t_max, double& t) {
  const Vec3 lo = to_local(p, o - p.a);
  const Vec3 ld = to_local(p, d);
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ld[i]) < 1e-15) {
      if (std::abs(lo[i]) > p.b[i]) return false;
      continue;
    }
    const double inv = 1.0 / ld[i];
    double ta = (-p.b[i] - lo[i]) * inv;
    double tb = (p.b[i] - lo[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (accept(t0, t_max, t)) return true;
  return accept(t1, t_max, t);
}

bool intersect_ellipsoid(const Primitive& p, const Vec3& o, const Vec3& d, double t_max,
                         double& t) {
  // Scaling to the unit sphere is affine, so t keeps its meaning.
  const Vec3 lo = to_local(p, o - p.a).cwiseQuotient(p.b);
  const Vec3 ld = to_local(p, d).cwiseQuotient(p.b);
  const double qa = ld.squaredNorm();
  const double qb = lo.dot(ld);
  const double disc = qb * qb - qa * (lo.squaredNorm() - 1.0);
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  if (accept((-qb - s) / qa, t_max, t)) return true;
  return accept((-qb + s) / qa, t_max, t);
}

bool intersect_cylinder(const Primitive& p, const Vec3& o, const Vec3& d, double t_max,
                        double& t) {
  const double ox = o.x() - p.a.x();
  const double oy = o.y() - p.a.y();
  const double r2 = p.radius_m * p.radius_m;
  const double z0 = p.a.z();
  const double z1 = p.b.z();
  double best = t_max;
  bool hit = false;
  const double qa = d.x() * d.x() + d.y() * d.y();
  if (qa > 1e-15) {
    const double qb = ox * d.x() + oy * d.y();
    const double disc = qb * qb - qa * (ox * ox + oy * oy - r2);
    if (disc >= 0.0) {
      const double tc = (-qb - std::sqrt(disc)) / qa;
      const double z = o.z() + tc * d.z();
      if (tc > 0.0 && tc < best && z >= z0 && z <= z1) {
        best = tc;
        hit = true;
      }
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (const double zc : {z0, z1}) {
      const double tc = (zc - o.z()) / d.z();
      if (tc <= 0.0 || tc >= best) continue;
      const double x = ox + tc * d.x();
      const double y = oy + tc * d.y();
      if (x * x + y * y <= r2) {
        best = tc;
        hit = true;
      }
    }
  }
  if (hit) t = best;
  return hit;
}

}  // namespace

Primitive make_box(const Vec3& centre, const Vec3& half_extents, double yaw_rad,
                   float reflectivity) {
  Primitive p;
  p.shape = Shape::kBox;
  p.a = centre;
  p.b = half_extents;
  p.cos_yaw = std::cos(yaw_rad);
  p.sin_yaw = std::sin(yaw_rad);
  p.reflectivity = reflectivity;
  return p;
}

Primitive make_ellipsoid(const Vec3& centre, const Vec3& semi_axes, double yaw_rad,
                         float reflectivity) {
  Primitive p = make_box(centre, semi_axes, yaw_rad, reflectivity);
  p.shape = Shape::kEllipsoid;
  return p;
}

Primitive make_sphere(const Vec3& centre, double radius_m, float reflectivity) {
  Primitive p;
  p.shape = Shape::kSphere;
  p.a = centre;
  p.radius_m = radius_m;
  p.reflectivity = reflectivity;
  return p;
}

Primitive make_capsule(const Vec3& a, const Vec3& b, double radius_m, float reflectivity) {
  Primitive p;
  p.shape = Shape::kCapsule;
  p.a = a;
  p.b = b;
  p.radius_m = radius_m;
  p.reflectivity = reflectivity;
  return p;
}

Primitive make_cylinder(const Vec3& base_centre, double height_m, double radius_m,
                        float reflectivity) {
  Primitive p;
  p.shape = Shape::kCylinder;
  p.a = base_centre;
  p.b = Vec3(base_centre.x(), base_centre.y(), base_centre.z() + height_m);
  p.radius_m = radius_m;
  p.reflectivity = reflectivity;
  return p;
}

Primitive transformed(const Primitive& p, Xy at, double yaw_rad) {
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  auto place = [&](const Vec3& v) {
    return Vec3(c * v.x() - s * v.y() + at.x_m, s * v.x() + c * v.y() + at.y_m, v.z());
  };
  Primitive q = p;
  q.a = place(p.a);
  switch (p.shape) {
    case Shape::kCapsule:
      q.b = place(p.b);
      break;
    case Shape::kCylinder:
      q.b = Vec3(q.a.x(), q.a.y(), p.b.z());
      break;
    case Shape::kBox:
    case Shape::kEllipsoid:
      // Compose the rotations: (c, s) ∘ (cos_yaw, sin_yaw).
      q.cos_yaw = c * p.cos_yaw - s * p.sin_yaw;
      q.sin_yaw = s * p.cos_yaw + c * p.sin_yaw;
      break;
    case Shape::kSphere:
      break;
  }
  return q;
}

Aabb bounds(const Primitive& p) {
  Aabb box;
  switch (p.shape) {
    case Shape::kBox:
    case Shape::kEllipsoid: {
      // Half extent of a yawed box along world x and y.
      const double hx = std::abs(p.cos_yaw) * p.b.x() + std::abs(p.sin_yaw) * p.b.y();
      const double hy = std::abs(p.sin_yaw) * p.b.x() + std::abs(p.cos_yaw) * p.b.y();
      const Vec3 h(hx, hy, p.b.z());
      box.extend(p.a - h);
      box.extend(p.a + h);
      break;
    }
    case Shape::kSphere:
      box.extend(p.a - Vec3::Constant(p.radius_m));
      box.extend(p.a + Vec3::Constant(p.radius_m));
      break;
    case Shape::kCapsule:
      box.extend(p.a - Vec3::Constant(p.radius_m));
      box.extend(p.a + Vec3::Constant(p.radius_m));
      box.extend(p.b - Vec3::Constant(p.radius_m));
      box.extend(p.b + Vec3::Constant(p.radius_m));
      break;
    case Shape::kCylinder:
      box.extend(Vec3(p.a.x() - p.radius_m, p.a.y() - p.radius_m, p.a.z()));
      box.extend(Vec3(p.a.x() + p.radius_m, p.a.y() + p.radius_m, p.b.z()));
      break;
  }
  return box;
}

bool intersect(const Primitive& p, const Vec3& o, const Vec3& d, double t_max, double& t) {
  switch (p.shape) {
    case Shape::kBox:
      return intersect_box(p, o, d, t_max, t);
    case Shape::kEllipsoid:
      return intersect_ellipsoid(p, o, d, t_max, t);
    case Shape::kSphere:
      return intersect_sphere(p.a, p.radius_m, o, d, t_max, t);
    case Shape::kCapsule:
      return intersect_capsule(p, o, d, t_max, t);
    case Shape::kCylinder:
      return intersect_cylinder(p, o, d, t_max, t);
  }
  return false;
}

}  // namespace motl::sim
