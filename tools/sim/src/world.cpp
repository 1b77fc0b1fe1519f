// World construction (static geometry, movers, robot) and time queries. People are built in
// population.cpp.

#include <cmath>

#include "motl/sim/world.hpp"

namespace motl::sim {
namespace {

Vec3 rotate_xy(double yaw, const Vec3& v) {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

Aabb local_bounds(const std::vector<Primitive>& prims) {
  Aabb box;
  for (const Primitive& p : prims) box.extend(bounds(p));
  return box;
}

OrientedBox box_from_local(const Aabb& local, Xy at, double yaw) {
  OrientedBox b;
  const Vec3 c = rotate_xy(yaw, 0.5 * (local.min + local.max));
  b.centre = Vec3(c.x() + at.x_m, c.y() + at.y_m, c.z());
  b.size = local.max - local.min;
  b.yaw_rad = yaw;
  return b;
}

}  // namespace

Pose3 mounted_pose(const Pose2& base, const MountPose& mount) {
  using Eigen::AngleAxisd;
  const Eigen::Matrix3d base_r = AngleAxisd(base.yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  // Fixed-axis roll, pitch, yaw (REP-103): R = Rz(yaw) · Ry(pitch) · Rx(roll).
  const Eigen::Matrix3d mount_r = (AngleAxisd(mount.yaw_rad, Vec3::UnitZ()) *
                                   AngleAxisd(mount.pitch_rad, Vec3::UnitY()) *
                                   AngleAxisd(mount.roll_rad, Vec3::UnitX()))
                                      .toRotationMatrix();
  Pose3 p;
  p.rotation = base_r * mount_r;
  p.translation = Vec3(base.x_m, base.y_m, 0.0) + base_r * Vec3(mount.x_m, mount.y_m, mount.z_m);
  return p;
}

std::uint32_t World::add_object(ObjectClass c, std::string name) {
  const auto id = static_cast<std::uint32_t>(objects_.size());
  if (id > 0xFFFF) throw SceneError(scene_.name + ": more than 65535 objects");
  objects_.push_back({id, c, std::move(name)});
  return id;
}

void World::add_static(const StaticSpec& s) {
  Body body;
  body.object_class = s.object_class;
  const float refl = static_cast<float>(s.reflectivity);
  auto& out = body.primitives;
  std::vector<Primitive> local;
  switch (s.kind) {
    case StaticKind::kWall: {
      const double dx = s.to.x_m - s.at.x_m;
      const double dy = s.to.y_m - s.at.y_m;
      // Extend by the thickness so that walls meeting at a corner close it.
      const double length = std::hypot(dx, dy) + s.thickness_m;
      out.push_back(make_box(Vec3(s.at.x_m + 0.5 * dx, s.at.y_m + 0.5 * dy, 0.5 * s.height_m),
                             Vec3(0.5 * length, 0.5 * s.thickness_m, 0.5 * s.height_m),
                             std::atan2(dy, dx), refl));
      break;
    }
    case StaticKind::kPillar:
    case StaticKind::kBin:
      out.push_back(make_cylinder(Vec3(s.at.x_m, s.at.y_m, 0.0), s.height_m, s.radius_m, refl));
      break;
    case StaticKind::kPlant:
      // Pot and foliage; leaves return weakly.
      out.push_back(make_cylinder(Vec3(s.at.x_m, s.at.y_m, 0.0), 0.35 * s.height_m,
                                  0.6 * s.radius_m, refl));
      out.push_back(make_ellipsoid(Vec3(s.at.x_m, s.at.y_m, 0.66 * s.height_m),
                                   Vec3(s.radius_m, s.radius_m, 0.34 * s.height_m), 0.0, 0.5f * refl));
      break;
    case StaticKind::kBox:
      local.push_back(make_box(Vec3(0, 0, 0.5 * s.height_m),
                               Vec3(0.5 * s.length_m, 0.5 * s.width_m, 0.5 * s.height_m), 0.0, refl));
      break;
    case StaticKind::kTable: {
      const double hx = 0.5 * s.length_m;
      const double hy = 0.5 * s.width_m;
      local.push_back(make_box(Vec3(0, 0, s.height_m - 0.02), Vec3(hx, hy, 0.02), 0.0, refl));
      for (const double x : {-hx + 0.05, hx - 0.05}) {
        for (const double y : {-hy + 0.05, hy - 0.05}) {
          local.push_back(make_cylinder(Vec3(x, y, 0.0), s.height_m - 0.04, 0.025, refl));
          local.back().part = Part::kFurnitureLeg;
        }
      }
      break;
    }
    case StaticKind::kBench:
    case StaticKind::kChair: {
      // Local x: the sitter's facing; y: along the seat row; width_m is the seat depth.
      const double d = 0.5 * s.width_m;
      const double l = 0.5 * s.length_m;
      const double h = s.height_m;
      local.push_back(make_box(Vec3(0, 0, h - 0.03), Vec3(d, l, 0.03), 0.0, refl));
      local.push_back(make_box(Vec3(-d + 0.03, 0, h + 0.22), Vec3(0.025, l, 0.18), 0.0, refl));
      if (s.kind == StaticKind::kBench) {
        for (const double y : {-l + 0.1, l - 0.1}) {
          local.push_back(make_box(Vec3(0, y, 0.5 * (h - 0.06)), Vec3(d - 0.05, 0.03, 0.5 * (h - 0.06)),
                                   0.0, refl));
          local.back().part = Part::kFurnitureLeg;
        }
      } else {
        for (const double x : {-d + 0.03, d - 0.03}) {
          for (const double y : {-l + 0.03, l - 0.03}) {
            local.push_back(make_cylinder(Vec3(x, y, 0.0), h - 0.06, 0.015, refl));
            local.back().part = Part::kFurnitureLeg;
          }
        }
      }
      break;
    }
  }
  for (const Primitive& p : local) out.push_back(transformed(p, s.at, s.yaw_rad));
  body.id = add_object(s.object_class, s.name.empty() ? std::string("static_") +
                                                           std::to_string(objects_.size())
                                                     : s.name);
  body.bounds = local_bounds(out);
  statics_.push_back(std::move(body));

  if (s.kind == StaticKind::kBench || s.kind == StaticKind::kChair) {
    const int n = s.kind == StaticKind::kChair ? 1
                  : s.seats > 0               ? s.seats
                                              : std::max(1, static_cast<int>(s.length_m / 0.6));
    for (int i = 0; i < n; ++i) {
      const double y = (i - 0.5 * (n - 1)) * s.length_m / n;
      const Vec3 p = rotate_xy(s.yaw_rad, Vec3(-0.5 * s.width_m + 0.15, y, 0.0));
      seats_.push_back({{s.at.x_m + p.x(), s.at.y_m + p.y()}, s.yaw_rad, s.height_m,
                        statics_.back().id, objects_.back().name});
    }
  }
}

World::World(const Scene& scene, std::uint64_t seed, double horizon_s) : scene_(scene) {
  objects_.push_back({kNoObject, ObjectClass::kNone, "none"});
  add_object(ObjectClass::kFloor, "floor");
  add_object(ObjectClass::kCeiling, "ceiling");  // id 2 is reserved even without a ceiling
  for (const StaticSpec& s : scene_.statics) add_static(s);

  for (const MoverSpec& m : scene_.movers) {
    MoverTrack track;
    track.object_class = m.object_class;
    const char* kind = m.object_class == ObjectClass::kTrolley ? "trolley" : "cleaning_machine";
    track.id = add_object(m.object_class, m.name.empty() ? std::string(kind) + "_" +
                                                              std::to_string(objects_.size())
                                                        : m.name);
    const float refl = static_cast<float>(m.reflectivity);
    if (m.object_class == ObjectClass::kTrolley) {
      trolley_primitives(refl, track.local);
    } else {
      cleaning_machine_primitives(refl, track.local);
    }
    track.local_bounds = local_bounds(track.local);
    const double yaw0 = std::atan2(m.path[1].y_m - m.path[0].y_m, m.path[1].x_m - m.path[0].x_m);
    track.timeline.begin(m.start_s, m.path[0], yaw0);
    do {
      for (std::size_t i = 1; i < m.path.size(); ++i) {
        track.timeline.walk_to(m.path[i], m.speed_mps, m.turn_rate_rad_s);
      }
      if (m.loop) track.timeline.walk_to(m.path[0], m.speed_mps, m.turn_rate_rad_s);
    } while (m.loop && track.timeline.now_s() < horizon_s);
    movers_.push_back(std::move(track));
  }

  const RobotSpec& r = scene_.robot;
  robot_.begin(0.0, r.path[0], r.start_yaw_rad);
  if (r.path.size() > 1 && r.speed_mps > 0.0) {
    do {
      for (std::size_t i = 1; i < r.path.size(); ++i) {
        robot_.walk_to(r.path[i], r.speed_mps, r.turn_rate_rad_s);
      }
      if (r.loop) robot_.walk_to(r.path[0], r.speed_mps, r.turn_rate_rad_s);
    } while (r.loop && robot_.now_s() < horizon_s);
  }

  build_people(seed, horizon_s);
}

Pose2 World::robot_pose(double t_s) const {
  const Placement p = robot_.at(t_s);
  return {p.position.x_m, p.position.y_m, p.yaw_rad};
}

double World::robot_speed_mps(double t_s) const { return robot_.at(t_s).speed_mps; }

bool World::person_present(std::size_t index, double t_s) const {
  const PersonTrack& p = people_[index];
  switch (p.follow) {
    case PersonTrack::Follow::kNone:
      return p.timeline.present(t_s);
    case PersonTrack::Follow::kPerson:
      return person_present(static_cast<std::size_t>(p.follow_index), t_s);
    case PersonTrack::Follow::kMover:
      return mover_present(static_cast<std::size_t>(p.follow_index), t_s);
  }
  return false;
}

bool World::mover_present(std::size_t index, double t_s) const {
  return movers_[index].timeline.present(t_s);
}

Placement World::person_placement(std::size_t index, double t_s) const {
  const PersonTrack& p = people_[index];
  if (p.follow == PersonTrack::Follow::kNone) return p.timeline.at(t_s);
  Placement lead = p.follow == PersonTrack::Follow::kPerson
                       ? person_placement(static_cast<std::size_t>(p.follow_index), t_s)
                       : movers_[static_cast<std::size_t>(p.follow_index)].timeline.at(t_s);
  if (lead.activity == Activity::kSitting) {
    const std::size_t seat = static_cast<std::size_t>(lead.seat + p.member_index);
    if (lead.seat >= 0 && seat < seats_.size() &&
        seats_[seat].object_id == seats_[static_cast<std::size_t>(lead.seat)].object_id) {
      lead.position = seats_[seat].position;
      lead.yaw_rad = seats_[seat].yaw_rad;
      lead.seat = static_cast<int>(seat);
      return lead;
    }
    lead.activity = Activity::kStanding;
    lead.seat = -1;
  }
  const Vec3 off = rotate_xy(lead.yaw_rad, Vec3(p.follow_offset.x_m, p.follow_offset.y_m, 0.0));
  lead.position = {lead.position.x_m + off.x(), lead.position.y_m + off.y()};
  return lead;
}

namespace {

void person_local(const World& w, const PersonTrack& p, const Placement& pl,
                  std::vector<Primitive>& out) {
  const double seat_h = pl.seat >= 0 ? w.seats()[static_cast<std::size_t>(pl.seat)].height_m : 0.45;
  person_primitives(p.body, pl.activity, gait_phase_rad(p.body, pl.distance_m), seat_h, out);
}

}  // namespace

void World::pose_person(std::size_t index, double t_s, std::vector<Primitive>& out) const {
  const Placement pl = person_placement(index, t_s);
  thread_local std::vector<Primitive> local;
  local.clear();
  person_local(*this, people_[index], pl, local);
  for (const Primitive& p : local) out.push_back(transformed(p, pl.position, pl.yaw_rad));
}

void World::pose_mover(std::size_t index, double t_s, std::vector<Primitive>& out) const {
  const Placement pl = movers_[index].timeline.at(t_s);
  for (const Primitive& p : movers_[index].local) {
    out.push_back(transformed(p, pl.position, pl.yaw_rad));
  }
}

OrientedBox World::person_box(std::size_t index, double t_s) const {
  const Placement pl = person_placement(index, t_s);
  std::vector<Primitive> local;
  person_local(*this, people_[index], pl, local);
  return box_from_local(local_bounds(local), pl.position, pl.yaw_rad);
}

OrientedBox World::mover_box(std::size_t index, double t_s) const {
  const Placement pl = movers_[index].timeline.at(t_s);
  return box_from_local(movers_[index].local_bounds, pl.position, pl.yaw_rad);
}

}  // namespace motl::sim
