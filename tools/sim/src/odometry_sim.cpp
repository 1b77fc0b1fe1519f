#include "motl/sim/odometry_sim.hpp"

#include <algorithm>
#include <cmath>

namespace motl::sim {

OdometrySimulator::OdometrySimulator(const World& world, TimeNs start_utc_ns, std::uint64_t seed,
                                     OdometryNoise noise)
    : world_(world),
      start_ns_(start_utc_ns),
      period_ns_(static_cast<TimeNs>(std::llround(1e9 / std::max(noise.rate_hz, 1e-3)))),
      noise_(noise),
      rng_(mix_seed(seed, 4)),
      distance_scale_(1.0 + noise.distance_scale_std * rng_.normal()),
      yaw_scale_(1.0 + noise.yaw_scale_std * rng_.normal()),
      yaw_bias_rad_per_m_(noise.yaw_bias_std_rad_per_m * rng_.normal()),
      last_truth_(world.robot_pose(0.0)) {}

Odometry OdometrySimulator::next() {
  const double t_s = static_cast<double>(index_) * static_cast<double>(period_ns_) * 1e-9;
  const double dt_s = static_cast<double>(period_ns_) * 1e-9;
  Odometry o;
  o.stamp_ns = next_stamp_ns();
  o.has_velocity = true;
  if (index_ > 0) {
    const Pose2 truth = world_.robot_pose(t_s);
    // The true step in the previous robot frame.
    const double c = std::cos(last_truth_.yaw_rad);
    const double s = std::sin(last_truth_.yaw_rad);
    const double wx = truth.x_m - last_truth_.x_m;
    const double wy = truth.y_m - last_truth_.y_m;
    const double dx = c * wx + s * wy;
    const double dy = -s * wx + c * wy;
    const double dyaw = wrap_angle(truth.yaw_rad - last_truth_.yaw_rad);
    const double d = std::hypot(dx, dy);
    double ox = dx * distance_scale_;
    double oy = dy * distance_scale_;
    double oyaw = dyaw * yaw_scale_ + yaw_bias_rad_per_m_ * d;
    if (d > 0.0) {
      const double sigma = noise_.distance_noise_m_per_sqrt_m * std::sqrt(d);
      ox += sigma * rng_.normal();
      oy += sigma * rng_.normal();
    }
    if (d > 0.0 || dyaw != 0.0) {
      const double sigma = std::hypot(noise_.yaw_noise_rad_per_sqrt_rad * std::sqrt(std::abs(dyaw)),
                                      noise_.yaw_noise_rad_per_sqrt_m * std::sqrt(d));
      oyaw += sigma * rng_.normal();
    }
    const Eigen::Vector2d step = rotation(pose_.yaw_rad) * Eigen::Vector2d(ox, oy);
    pose_.x_m += step.x();
    pose_.y_m += step.y();
    pose_.yaw_rad = wrap_angle(pose_.yaw_rad + oyaw);
    o.forward_mps = ox / dt_s;
    o.left_mps = oy / dt_s;
    o.yaw_rate_radps = oyaw / dt_s;
    last_truth_ = truth;
  }
  o.x_m = pose_.x_m;
  o.y_m = pose_.y_m;
  o.yaw_rad = pose_.yaw_rad;
  ++index_;
  return o;
}

}  // namespace motl::sim
