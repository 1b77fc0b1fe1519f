#pragma once
// Ray-primitive intersection for the simulator's world. Every shape is either axis-symmetric about
// z or rotated only about z (yaw): the world is a floor plan with upright things on it, which keeps
// each test a handful of multiplications.
//
// Contract of every intersect_* function: `o` is the ray origin, `d` a unit direction, and the
// result is the smallest t with 0 < t < t_max where o + t·d lies on the surface; false when there
// is none. Origins inside a solid report the exit point (we never cast from inside objects).

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "motl/sim/object_class.hpp"

namespace motl::sim {

using Vec3 = Eigen::Vector3d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

struct Xy {
  double x_m = 0.0;
  double y_m = 0.0;
};

// Axis-aligned box; default constructed empty (min > max).
struct Aabb {
  Vec3 min{Vec3::Constant(std::numeric_limits<double>::infinity())};
  Vec3 max{Vec3::Constant(-std::numeric_limits<double>::infinity())};

  bool empty() const { return min.x() > max.x(); }
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
};

enum class Shape : std::uint8_t {
  kBox,        // centre a, half extents b (in the yawed frame)
  kEllipsoid,  // centre a, semi-axes b (in the yawed frame)
  kSphere,     // centre a, radius
  kCapsule,    // segment a-b, radius
  kCylinder,   // upright: base centre a, top z = b.z(), radius
};

struct Primitive {
  Shape shape = Shape::kBox;
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius_m = 0.0;
  double cos_yaw = 1.0;
  double sin_yaw = 0.0;
  float reflectivity = 0.0f;  // VLP-16 calibrated reflectivity scale, 0..255
  Part part = Part::kNone;    // which part of its object this is (fills padding: same size)
};

// Constructors that keep the meaning of a and b in one place.
Primitive make_box(const Vec3& centre, const Vec3& half_extents, double yaw_rad, float reflectivity);
Primitive make_ellipsoid(const Vec3& centre, const Vec3& semi_axes, double yaw_rad,
                         float reflectivity);
Primitive make_sphere(const Vec3& centre, double radius_m, float reflectivity);
Primitive make_capsule(const Vec3& a, const Vec3& b, double radius_m, float reflectivity);
Primitive make_cylinder(const Vec3& base_centre, double height_m, double radius_m,
                        float reflectivity);

// `p` placed into a frame rotated by yaw about z and then translated by (x, y, 0).
Primitive transformed(const Primitive& p, Xy at, double yaw_rad);

Aabb bounds(const Primitive& p);

// Slab test; `inv_d` is 1/d per component (±inf for zero components is fine).
inline bool intersects_aabb(const Vec3& o, const Vec3& inv_d, const Aabb& box, double t_max) {
  double t0 = 0.0;
  double t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    double ta = (box.min[i] - o[i]) * inv_d[i];
    double tb = (box.max[i] - o[i]) * inv_d[i];
    if (ta > tb) std::swap(ta, tb);
    // NaN (0·inf, ray in a slab face) compares false and keeps the interval, which is conservative.
    if (ta > t0) t0 = ta;
    if (tb < t1) t1 = tb;
    if (t0 > t1) return false;
  }
  return true;
}

bool intersect(const Primitive& p, const Vec3& o, const Vec3& d, double t_max, double& t);

}  // namespace motl::sim
