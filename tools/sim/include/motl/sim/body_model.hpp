#pragma once
// Articulated bodies made of capsules, ellipsoids and spheres, in the body's own frame: origin on
// the floor below the pelvis, x forward, y left, z up. People swing legs and arms with the gait
// phase and sit with bent legs on a seat; trolleys and cleaning machines are rigid.

#include <vector>

#include "motl/sim/geometry.hpp"
#include "motl/sim/rng.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/timeline.hpp"

namespace motl::sim {

struct BodyParams {
  double height_m = 1.75;
  double width_scale = 1.0;   // shoulders, hips and limb radii
  float top_reflectivity = 30.0f;
  float bottom_reflectivity = 20.0f;
  float skin_reflectivity = 50.0f;
  double stride_m = 1.4;      // distance of one full gait cycle (two steps)
  double phase_offset_rad = 0.0;
};

// Fills unset fields of `spec` from `rng` (heights 1.5–1.95 m, widths 0.85–1.2, clothing from
// dark to light). Always draws the same number of values, so fixed fields do not shift the
// stream of later people.
BodyParams make_body(const BodySpec& spec, Rng& rng);

// Gait phase from the distance walked.
double gait_phase_rad(const BodyParams& body, double distance_m);

// Appends the person's primitives (own frame). `seat_height_m` is used when sitting.
void person_primitives(const BodyParams& body, Activity activity, double gait_phase_rad,
                       double seat_height_m, std::vector<Primitive>& out);

// Largest horizontal distance of any part from the body origin (for culling).
double person_reach_m(const BodyParams& body);

// Rigid movers, own frame, x = direction of travel.
void trolley_primitives(float reflectivity, std::vector<Primitive>& out);
void cleaning_machine_primitives(float reflectivity, std::vector<Primitive>& out);
// Where the pusher of a trolley walks, in the trolley's frame.
inline constexpr double kPusherOffsetM = -0.85;

}  // namespace motl::sim
