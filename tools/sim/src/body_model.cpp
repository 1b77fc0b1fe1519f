// Proportions after Drillis & Contini's segment lengths as fractions of body height
// (thigh 0.245 H, shank 0.246 H, upper arm 0.186 H, forearm+hand 0.254 H, shoulder 0.818 H).

#include "motl/sim/body_model.hpp"

#include <algorithm>
#include <cmath>

namespace motl::sim {
namespace {

float pick(double fixed, double drawn) {
  return static_cast<float>(fixed >= 0.0 ? fixed : drawn);
}

Primitive tagged(Primitive p, Part part) {
  p.part = part;
  return p;
}

// Body frame +y is the person's left.
Part thigh_of(double side) { return side > 0.0 ? Part::kLeftThigh : Part::kRightThigh; }
Part shin_of(double side) { return side > 0.0 ? Part::kLeftShin : Part::kRightShin; }
Part arm_of(double side) { return side > 0.0 ? Part::kLeftArm : Part::kRightArm; }

// A two-segment limb hanging from `root`, swung by `swing` about the y axis (positive = forward)
// and bent at the middle joint by `bend` (positive bends the lower segment backwards, like a knee).
void add_limb(const Vec3& root, double upper_m, double lower_m, double swing, double bend,
              double r_upper, double r_lower, float refl_upper, float refl_lower, Part upper,
              Part lower, std::vector<Primitive>& out) {
  const Vec3 joint = root + upper_m * Vec3(std::sin(swing), 0.0, -std::cos(swing));
  const double lower_angle = swing - bend;
  const Vec3 end = joint + lower_m * Vec3(std::sin(lower_angle), 0.0, -std::cos(lower_angle));
  out.push_back(tagged(make_capsule(root, joint, r_upper, refl_upper), upper));
  out.push_back(tagged(make_capsule(joint, end, r_lower, refl_lower), lower));
}

}  // namespace

BodyParams make_body(const BodySpec& spec, Rng& rng) {
  BodyParams b;
  // Draw everything first so that the stream does not depend on which fields are fixed.
  const double height = std::clamp(1.72 + 0.09 * rng.normal(), 1.5, 1.95);
  const double width = rng.uniform(0.85, 1.2);
  const double top = rng.bernoulli(0.5) ? rng.uniform(4, 25) : rng.uniform(25, 90);
  const double bottom = rng.uniform(4, 50);
  const double skin = rng.uniform(25, 60);
  const double phase = rng.uniform(0.0, 2.0 * kPi);
  b.height_m = spec.height_m >= 0.0 ? spec.height_m : height;
  b.width_scale = spec.width_scale >= 0.0 ? spec.width_scale : width;
  b.top_reflectivity = pick(spec.top_reflectivity, top);
  b.bottom_reflectivity = pick(spec.bottom_reflectivity, bottom);
  b.skin_reflectivity = pick(spec.skin_reflectivity, skin);
  b.stride_m = 0.8 * b.height_m;
  b.phase_offset_rad = phase;
  return b;
}

double gait_phase_rad(const BodyParams& body, double distance_m) {
  return body.phase_offset_rad + 2.0 * kPi * distance_m / body.stride_m;
}

double person_reach_m(const BodyParams& body) { return 0.45 * body.height_m * body.width_scale; }

void person_primitives(const BodyParams& b, Activity activity, double phase, double seat_height_m,
                       std::vector<Primitive>& out) {
  const double h = b.height_m;
  const double w = b.width_scale;
  const double thigh = 0.245 * h;
  const double shank = 0.246 * h + 0.039 * h;  // shank + ankle height: the legs reach the floor
  const double upper_arm = 0.186 * h;
  const double forearm = 0.22 * h;
  const double hip_half = 0.085 * w;
  const double shoulder_half = 0.115 * h * w;  // biacromial ≈ 0.23 H
  const double r_thigh = 0.07 * w;
  const double r_shank = 0.05 * w;
  const double r_arm = 0.042 * w;
  const double head_r = 0.065 * h;

  const bool sitting = activity == Activity::kSitting;
  const double hip_z = sitting ? seat_height_m + r_thigh : thigh + shank;
  // The standing shoulder is at 0.818 H; sitting lowers the whole trunk with the hips.
  const double shoulder_z = hip_z + (0.818 - 0.53) * h;
  const double trunk_half = 0.5 * (shoulder_z - hip_z) + 0.03 * h;
  const double trunk_x = sitting ? -0.03 : 0.0;
  out.push_back(tagged(make_ellipsoid(Vec3(trunk_x, 0.0, 0.5 * (hip_z + shoulder_z)),
                                      Vec3(0.11 * w, shoulder_half + 0.01, trunk_half), 0.0,
                                      b.top_reflectivity),
                       Part::kTorso));
  out.push_back(tagged(make_sphere(Vec3(trunk_x + 0.01, 0.0, shoulder_z + 0.05 * h + head_r), head_r,
                                   b.skin_reflectivity),
                       Part::kHead));

  if (sitting) {
    for (const double side : {1.0, -1.0}) {
      const Vec3 hip(0.0, side * hip_half, hip_z);
      const Vec3 knee = hip + Vec3(thigh, 0.0, 0.0);
      const Vec3 foot(thigh + 0.06, side * (hip_half + 0.02), r_shank);
      out.push_back(tagged(make_capsule(hip, knee, r_thigh, b.bottom_reflectivity), thigh_of(side)));
      out.push_back(tagged(make_capsule(knee, foot, r_shank, b.bottom_reflectivity), shin_of(side)));
      // Upper arms hang, forearms rest on the thighs.
      const Vec3 shoulder(trunk_x, side * shoulder_half, shoulder_z - 0.03);
      add_limb(shoulder, upper_arm, forearm, 0.15, -1.35, r_arm, r_arm * 0.9, b.top_reflectivity,
               b.skin_reflectivity, arm_of(side), arm_of(side), out);
    }
    return;
  }

  // Walking: hip flexion ±0.4 rad, the knee bends during swing (when the thigh moves forward);
  // arms swing opposite to the leg on their side. Standing keeps a slight idle posture.
  const bool walking = activity == Activity::kWalking;
  for (const double side : {1.0, -1.0}) {
    const double p = side > 0.0 ? phase : phase + kPi;
    const double swing = walking ? 0.4 * std::sin(p) : 0.0;
    const double knee = walking ? 0.1 + 0.6 * std::max(0.0, std::cos(p)) : 0.03;
    add_limb(Vec3(0.0, side * hip_half, hip_z), thigh, shank, swing, knee, r_thigh, r_shank,
             b.bottom_reflectivity, b.bottom_reflectivity, thigh_of(side), shin_of(side), out);
    const double arm_swing = walking ? -0.35 * std::sin(p) : 0.05;
    const double elbow = walking ? -0.25 - 0.15 * std::max(0.0, -std::sin(p)) : -0.1;
    add_limb(Vec3(0.0, side * (shoulder_half + 0.02), shoulder_z - 0.03), upper_arm, forearm,
             arm_swing, elbow, r_arm, r_arm * 0.9, b.top_reflectivity, b.skin_reflectivity,
             arm_of(side), arm_of(side), out);
  }
}

void trolley_primitives(float refl, std::vector<Primitive>& out) {
  // A platform trolley with a mesh cage: low deck, cage walls (boxes), handle at the back.
  out.push_back(make_box(Vec3(0.0, 0.0, 0.18), Vec3(0.55, 0.32, 0.04), 0.0, refl));
  out.push_back(make_box(Vec3(0.0, 0.0, 0.6), Vec3(0.5, 0.3, 0.38), 0.0, refl * 0.6f));
  out.push_back(make_capsule(Vec3(-0.58, 0.3, 1.0), Vec3(-0.58, -0.3, 1.0), 0.02, refl));
  for (const double x : {-0.45, 0.45}) {
    for (const double y : {-0.25, 0.25}) {
      out.push_back(tagged(make_cylinder(Vec3(x, y, 0.0), 0.14, 0.07, 10.0f), Part::kWheel));
    }
  }
}

void cleaning_machine_primitives(float refl, std::vector<Primitive>& out) {
  // Ride-on floor scrubber: body, rounded front, seat back and a driver-less steering column.
  out.push_back(make_box(Vec3(-0.1, 0.0, 0.5), Vec3(0.6, 0.4, 0.45), 0.0, refl));
  out.push_back(make_cylinder(Vec3(0.5, 0.0, 0.05), 0.8, 0.4, refl));
  out.push_back(make_box(Vec3(-0.55, 0.0, 1.15), Vec3(0.1, 0.3, 0.2), 0.0, 15.0f));
  out.push_back(make_capsule(Vec3(0.35, 0.0, 0.95), Vec3(0.25, 0.0, 1.3), 0.04, 20.0f));
  out.push_back(make_box(Vec3(0.7, 0.0, 0.04), Vec3(0.12, 0.5, 0.04), 0.0, 80.0f));
}

}  // namespace motl::sim
