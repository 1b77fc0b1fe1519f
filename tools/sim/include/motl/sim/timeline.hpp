#pragma once
// Where a moving thing is at any time: a list of straight walks, turns on the spot and holds,
// built once from a plan and then queried as a pure function of time. Used for people, the robot
// and the non-human movers alike.

#include <cstdint>
#include <limits>
#include <vector>

#include "motl/sim/geometry.hpp"

namespace motl::sim {

enum class Activity : std::uint8_t { kWalking = 0, kStanding = 1, kSitting = 2 };
const char* to_string(Activity a);

struct Placement {
  Xy position;
  double yaw_rad = 0.0;
  Activity activity = Activity::kStanding;
  double distance_m = 0.0;  // cumulative distance travelled: drives the gait phase
  double speed_mps = 0.0;
  int seat = -1;            // index into World::seats() while sitting
};

// Thread-compatible; immutable once built.
class Timeline {
 public:
  // Starts the timeline at t_s, standing at p facing yaw.
  void begin(double t_s, Xy p, double yaw_rad);
  // Straight walk at speed; with turn_rate_rad_s > 0 first turns on the spot towards the target,
  // otherwise the heading snaps (people).
  void walk_to(Xy p, double speed_mps, double turn_rate_rad_s = 0.0);
  void turn_to(double yaw_rad, double turn_rate_rad_s);
  // Stays at the current place (or at `p`, `yaw_rad` for a seat) for duration_s.
  void hold(double duration_s, Activity activity);
  void sit(double duration_s, Xy p, double yaw_rad, int seat);
  // The thing leaves the world at the current time.
  void vanish() { vanish_s_ = now_s_; }

  double now_s() const { return now_s_; }
  Xy position() const { return position_; }
  double yaw_rad() const { return yaw_rad_; }
  double appear_s() const { return appear_s_; }
  double vanish_s() const { return vanish_s_; }
  bool present(double t_s) const { return t_s >= appear_s_ && t_s < vanish_s_; }

  // Clamped to the first and last segment: before it begins it is where it begins, after the
  // end it stands where it ended.
  Placement at(double t_s) const;

 private:
  struct Segment {
    double t0_s = 0.0;
    double t1_s = 0.0;
    Xy p0, p1;
    double yaw0_rad = 0.0;
    double yaw1_rad = 0.0;  // unwrapped: yaw0 + signed turn
    double distance0_m = 0.0;
    Activity activity = Activity::kStanding;
    int seat = -1;
  };
  void push(const Segment& s);

  std::vector<Segment> segments_;
  double appear_s_ = 0.0;
  double vanish_s_ = std::numeric_limits<double>::infinity();
  double now_s_ = 0.0;
  Xy position_;
  double yaw_rad_ = 0.0;
  double distance_m_ = 0.0;
};

// Angle in (-pi, pi].
double wrap_pi(double a);

}  // namespace motl::sim
