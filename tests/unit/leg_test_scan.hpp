#pragma once
// Hand-built UTM-30LX-like scans for the leg detector tests: exact ray casting of circles (legs,
// pillars) and line segments (walls) in the sensor frame, no noise. Not a simulator: the shapes
// are placed by each test where it wants to know the answer.

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "motl/core/laser_scan.hpp"

namespace motl::test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

struct Circle {
  Eigen::Vector2d centre_m;
  double radius_m;
};
struct Segment {
  Eigen::Vector2d a_m, b_m;
};

// UTM-30LX geometry: 1081 steps of 0.25° from −135°, 25 ms a sweep, 0.1–30 m.
inline LaserScan empty_scan(std::size_t steps = 1081, double first_deg = -135.0, double increment_deg = 0.25) {
  LaserScan scan;
  scan.first_step_ns = 1'000'000'000;
  scan.step_period_ns = 25'000'000 / 1440;
  scan.first_angle_rad = first_deg * kDeg;
  scan.angle_increment_rad = increment_deg * kDeg;
  scan.min_range_m = 0.1f;
  scan.max_range_m = 30.0f;
  scan.range_m.assign(steps, std::numeric_limits<float>::quiet_NaN());
  return scan;
}

// Nearest hit of the ray from the origin along `d` (unit), or infinity.
inline double cast(const Eigen::Vector2d& d, const std::vector<Circle>& circles, const std::vector<Segment>& segments) {
  double best = std::numeric_limits<double>::infinity();
  for (const Circle& c : circles) {
    const double b = d.dot(c.centre_m);
    const double disc = b * b - (c.centre_m.squaredNorm() - c.radius_m * c.radius_m);
    if (disc < 0.0) continue;
    const double t = b - std::sqrt(disc);
    if (t > 0.0) best = std::min(best, t);
  }
  for (const Segment& s : segments) {
    const Eigen::Vector2d e = s.b_m - s.a_m;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-15) continue;
    const double t = (s.a_m.x() * e.y() - s.a_m.y() * e.x()) / denom;
    const double u = (s.a_m.x() * d.y() - s.a_m.y() * d.x()) / denom;
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

inline LaserScan render(const std::vector<Circle>& circles, const std::vector<Segment>& segments = {},
                        LaserScan scan = empty_scan()) {
  for (std::size_t i = 0; i < scan.range_m.size(); ++i) {
    const double a = scan.angle_rad(i);
    const double t = cast(Eigen::Vector2d(std::cos(a), std::sin(a)), circles, segments);
    if (t < scan.max_range_m) scan.range_m[i] = static_cast<float>(t);
  }
  return scan;
}

}  // namespace motl::test
