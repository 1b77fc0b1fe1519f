#pragma once
// Wheel odometry: the robot base's pose in the odometry frame, and a buffer that interpolates it
// at any detection's stamp, so the tracker can work in the odometry frame and the robot's own
// motion does not look like the people's (bayes_people_tracker tracks in target_frame = odom).
//
// Frames (REP-103/105): the robot frame has x forward, y left; the odometry frame is fixed to the
// world (it drifts with the wheels, which is harmless over a track's lifetime). A pose maps robot
// coordinates into odometry coordinates: p_odom = R(yaw) p_robot + (x, y).

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "motl/core/time.hpp"

namespace motl {

struct Pose2d {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// p_odom = pose * p_robot, and its inverse.
Eigen::Vector2d to_parent(const Pose2d& pose, const Eigen::Vector2d& p_child);
Eigen::Vector2d to_child(const Pose2d& pose, const Eigen::Vector2d& p_parent);
// Rotations only (for velocities and covariances).
Eigen::Matrix2d rotation(double yaw_rad);
// Wraps an angle to [-pi, pi).
double wrap_angle(double rad);

struct Odometry {
  TimeNs stamp_ns = 0;
  double x_m = 0.0;      // robot base in the odometry frame
  double y_m = 0.0;
  double yaw_rad = 0.0;
  // Velocities in the robot frame, when the base reports them (not used for interpolation).
  bool has_velocity = false;
  double forward_mps = 0.0;
  double left_mps = 0.0;
  double yaw_rate_radps = 0.0;

  Pose2d pose() const { return {x_m, y_m, yaw_rad}; }
};

// What a robot base can plausibly report, and how far its stamps may stray from the data
// timeline (motld: the host clock its sensors are mapped to). Any host on the LAN can send an
// odometry datagram: one far-future stamp would otherwise become the buffer's newest message and
// leave every later frame without a pose.
struct OdometryLimits {
  TimeNs max_future_ns = 1 * kNsPerS;   // ahead of the reference: clock skew of the base
  TimeNs max_past_ns = 10 * kNsPerS;    // behind it: older than any frame still looks up
  double max_abs_position_m = 1e5;      // odometry drifts, but not by 100 km
  double max_speed_mps = 10.0;          // |reported velocity|, when the base reports one
  double max_yaw_rate_radps = 10.0;
};

enum class OdometryCheck : std::uint8_t {
  kOk,
  kNonFinite,    // NaN or infinite pose or velocity
  kFuture,       // stamp more than max_future_ns after the reference
  kPast,         // stamp more than max_past_ns before the reference
  kImplausible,  // position or velocity beyond the limits
};
inline constexpr std::size_t kOdometryCheckCount = 5;
const char* to_string(OdometryCheck check);

// Checks one message against the limits and the data timeline's `reference_ns`. Pure.
OdometryCheck check_odometry(const Odometry& odometry, TimeNs reference_ns, const OdometryLimits& limits = {});

struct OdometryBufferOptions {
  std::size_t capacity = 3000;                   // messages kept: 60 s at 50 Hz
  TimeNs max_gap_ns = 500 * kNsPerMs;            // no interpolation across a longer silence
  TimeNs max_extrapolation_ns = 200 * kNsPerMs;  // a stamp this far past the newest message is
                                                 // answered with the newest pose (held, not
                                                 // extrapolated: a stopping robot is common)
};

enum class OdometryLookup : std::uint8_t {
  kOk,        // interpolated between two messages (or exactly on one)
  kHeld,      // after the newest message, within max_extrapolation_ns
  kEmpty,     // no message yet
  kTooOld,    // before the oldest message kept
  kTooNew,    // later than the newest message + max_extrapolation_ns
  kGap,       // the two neighbours are further apart than max_gap_ns
};
const char* to_string(OdometryLookup lookup);

// Time-ordered, bounded odometry history. Thread-compatible (owned by the tracker thread).
//
// add(): messages may arrive out of order; they are inserted in stamp order. A message with the
// stamp of one already held replaces it. A message older than everything held when the buffer is
// full is dropped (counted). When full, the oldest message is evicted.
class OdometryBuffer {
 public:
  explicit OdometryBuffer(OdometryBufferOptions options = {}) : options_(options) {}

  // Returns false (and counts) when the message is refused: non-finite values or dropped as too old.
  bool add(const Odometry& odometry);
  // The pose at `stamp_ns`: linear in position, shortest-arc in yaw between the two neighbours.
  OdometryLookup pose_at(TimeNs stamp_ns, Pose2d& out) const;

  bool empty() const { return messages_.empty(); }
  std::size_t size() const { return messages_.size(); }
  // Forgets every message (a new data timeline); the counters carry on.
  void clear() { messages_.clear(); }
  std::optional<TimeNs> newest_ns() const;
  std::uint64_t refused() const { return refused_; }
  std::uint64_t reordered() const { return reordered_; }

 private:
  OdometryBufferOptions options_;
  std::deque<Odometry> messages_;  // ascending stamp_ns, unique stamps
  std::uint64_t refused_ = 0;
  std::uint64_t reordered_ = 0;
};

}  // namespace motl
