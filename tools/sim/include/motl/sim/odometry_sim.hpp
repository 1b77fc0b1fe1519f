#pragma once
// Simulated wheel odometry of the robot (FORMATS.md "odom.csv", README "Odometry input"): the
// world's robot path seen through wheels that slip and are mis-calibrated, so it drifts the way
// a real base's odometry does. Deterministic: the same world, start and seed give the same
// messages. Owned by one thread.
//
// Each step integrates the true motion between two samples, expressed in the robot frame
// (dx, dy, dθ), with a per-run scale error on distance and heading (wheel radius and wheel-base
// calibration), a heading bias per metre driven, and white noise whose variance grows with the
// distance and angle of the step (Thrun et al., Probabilistic Robotics §5.4). A robot that stands
// still has odometry that stands still. The odometry frame starts at the robot's initial pose.

#include <cstdint>

#include "motl/core/odometry.hpp"
#include "motl/sim/rng.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {

struct OdometryNoise {
  double rate_hz = 50.0;
  double distance_scale_std = 0.01;   // per-run distance scale error (σ of the fraction)
  double yaw_scale_std = 0.01;        // per-run heading scale error
  double yaw_bias_std_rad_per_m = 0.002;  // per-run heading drift per metre travelled
  double distance_noise_m_per_sqrt_m = 0.01;   // σ = k·sqrt(step distance)
  double yaw_noise_rad_per_sqrt_rad = 0.01;    // σ = k·sqrt(|step angle|)
  double yaw_noise_rad_per_sqrt_m = 0.002;     // σ = k·sqrt(step distance)
};

class OdometrySimulator {
 public:
  OdometrySimulator(const World& world, TimeNs start_utc_ns, std::uint64_t seed, OdometryNoise noise = {});

  TimeNs period_ns() const { return period_ns_; }
  TimeNs next_stamp_ns() const { return start_ns_ + static_cast<TimeNs>(index_) * period_ns_; }
  // The message at next_stamp_ns() (the first is the initial pose, 0 0 0); then advances.
  Odometry next();

 private:
  const World& world_;
  TimeNs start_ns_;
  TimeNs period_ns_;
  OdometryNoise noise_;
  Rng rng_;
  double distance_scale_;
  double yaw_scale_;
  double yaw_bias_rad_per_m_;
  std::uint64_t index_ = 0;
  Pose2 last_truth_;
  Pose2d pose_;
};

}  // namespace motl::sim
