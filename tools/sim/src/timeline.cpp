#include "motl/sim/timeline.hpp"

#include <algorithm>
#include <cmath>

namespace motl::sim {

const char* to_string(Activity a) {
  switch (a) {
    case Activity::kWalking:
      return "walking";
    case Activity::kStanding:
      return "standing";
    case Activity::kSitting:
      return "sitting";
  }
  return "unknown";
}

double wrap_pi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

void Timeline::begin(double t_s, Xy p, double yaw_rad) {
  segments_.clear();
  appear_s_ = t_s;
  now_s_ = t_s;
  position_ = p;
  yaw_rad_ = yaw_rad;
  distance_m_ = 0.0;
}

void Timeline::push(const Segment& s) {
  if (s.t1_s <= s.t0_s) return;
  segments_.push_back(s);
  now_s_ = s.t1_s;
  position_ = s.p1;
  yaw_rad_ = s.yaw1_rad;
}

void Timeline::turn_to(double yaw_rad, double turn_rate_rad_s) {
  const double turn = wrap_pi(yaw_rad - yaw_rad_);
  Segment s;
  s.t0_s = now_s_;
  s.t1_s = now_s_ + std::abs(turn) / turn_rate_rad_s;
  s.p0 = s.p1 = position_;
  s.yaw0_rad = yaw_rad_;
  s.yaw1_rad = yaw_rad_ + turn;
  s.distance0_m = distance_m_;
  s.activity = Activity::kStanding;
  push(s);
  yaw_rad_ = wrap_pi(yaw_rad_);
}

void Timeline::walk_to(Xy p, double speed_mps, double turn_rate_rad_s) {
  const double dx = p.x_m - position_.x_m;
  const double dy = p.y_m - position_.y_m;
  const double length = std::hypot(dx, dy);
  if (length < 1e-6) return;
  const double heading = std::atan2(dy, dx);
  if (turn_rate_rad_s > 0.0) {
    turn_to(heading, turn_rate_rad_s);
  }
  Segment s;
  s.t0_s = now_s_;
  s.t1_s = now_s_ + length / speed_mps;
  s.p0 = position_;
  s.p1 = p;
  s.yaw0_rad = s.yaw1_rad = heading;
  s.distance0_m = distance_m_;
  s.activity = Activity::kWalking;
  push(s);
  distance_m_ += length;
}

void Timeline::hold(double duration_s, Activity activity) {
  Segment s;
  s.t0_s = now_s_;
  s.t1_s = now_s_ + duration_s;
  s.p0 = s.p1 = position_;
  s.yaw0_rad = s.yaw1_rad = yaw_rad_;
  s.distance0_m = distance_m_;
  s.activity = activity;
  push(s);
}

void Timeline::sit(double duration_s, Xy p, double yaw_rad, int seat) {
  Segment s;
  s.t0_s = now_s_;
  s.t1_s = now_s_ + duration_s;
  s.p0 = s.p1 = p;
  s.yaw0_rad = s.yaw1_rad = yaw_rad;
  s.distance0_m = distance_m_;
  s.activity = Activity::kSitting;
  s.seat = seat;
  push(s);
}

Placement Timeline::at(double t_s) const {
  Placement out;
  if (segments_.empty()) {
    out.position = position_;
    out.yaw_rad = yaw_rad_;
    out.distance_m = distance_m_;
    return out;
  }
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                             [](double t, const Segment& s) { return t < s.t1_s; });
  if (it == segments_.end()) {
    const Segment& last = segments_.back();
    out.position = last.p1;
    out.yaw_rad = wrap_pi(last.yaw1_rad);
    out.distance_m = distance_m_;
    out.activity = last.activity == Activity::kSitting ? Activity::kSitting : Activity::kStanding;
    out.seat = last.seat;
    return out;
  }
  const Segment& s = *it;
  const double f = std::clamp((t_s - s.t0_s) / (s.t1_s - s.t0_s), 0.0, 1.0);
  const double length = std::hypot(s.p1.x_m - s.p0.x_m, s.p1.y_m - s.p0.y_m);
  out.position = {s.p0.x_m + f * (s.p1.x_m - s.p0.x_m), s.p0.y_m + f * (s.p1.y_m - s.p0.y_m)};
  out.yaw_rad = wrap_pi(s.yaw0_rad + f * (s.yaw1_rad - s.yaw0_rad));
  out.activity = s.activity;
  out.distance_m = s.distance0_m + f * length;
  out.speed_mps = length / (s.t1_s - s.t0_s);
  out.seat = s.seat;
  return out;
}

}  // namespace motl::sim
