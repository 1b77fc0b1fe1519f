#include "motl/sim/truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace motl::sim {
namespace {

std::string fmt(const char* format, double a, double b, double c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

std::string vec(const Vec3& v) { return fmt("[%.3f,%.3f,%.3f]", v.x(), v.y(), v.z()); }

std::string box_json(const OrientedBox& b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", b.yaw_rad);
  return "{\"center\":" + vec(b.centre) + ",\"size\":" + vec(b.size) + ",\"yaw_rad\":" + buf + "}";
}

double yaw_of(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

// The box seen from the sensor: centre transformed, yaw relative to the sensor's heading
// (exact for a level sensor; with roll/pitch mounts it is the yaw of the projected heading).
OrientedBox to_sensor(const OrientedBox& w, const Pose3& sensor) {
  OrientedBox s = w;
  s.centre = sensor.rotation.transpose() * (w.centre - sensor.translation);
  s.yaw_rad = wrap_pi(w.yaw_rad - yaw_of(sensor.rotation));
  return s;
}

}  // namespace

TruthWriter::TruthWriter(const World& world, const Vlp16Renderer& renderer, std::ostream& out)
    : world_(world), renderer_(renderer), out_(out), stats_(world.objects().size()) {}

void TruthWriter::open(const SequenceInfo& s) {
  open_ = true;
  revolution_ = s.revolution;
  start_ns_ = s.stamp_ns;
  end_ns_ = s.stamp_ns;
}

void TruthWriter::add(const RenderedPacket& packet) {
  const bool dual = packet.packet.return_mode == vlp16::ReturnMode::kDual;
  std::size_t next_point = 0;
  for (std::size_t s = 0; s < packet.sequences.size(); ++s) {
    const SequenceInfo& seq = packet.sequences[s];
    if (open_ && seq.revolution != revolution_) close();
    if (!open_) open(seq);
    end_ns_ = seq.stamp_ns;
    for (; next_point < packet.points.size(); ++next_point) {
      const EmittedPoint& p = packet.points[next_point];
      // Dual packets hold one sequence per block pair (the even block carries the points).
      const std::size_t seq_of_point =
          (dual ? p.block : 2u * p.block) + p.record / vlp16::kLasers;
      if (seq_of_point != s) break;
      if (p.object_class != ObjectClass::kPerson && p.object_class != ObjectClass::kTrolley &&
          p.object_class != ObjectClass::kCleaningMachine) {
        continue;
      }
      Stats& st = stats_[p.object_id];
      if (st.points == 0) touched_.push_back(p.object_id);
      ++st.points;
      st.box.extend(Vec3(p.x_m, p.y_m, p.z_m));
    }
  }
}

void TruthWriter::close() {
  const TimeNs mid_ns = start_ns_ + (end_ns_ - start_ns_) / 2;
  const double t_s = renderer_.sim_time_s(mid_ns);
  const Pose2 robot = world_.robot_pose(t_s);
  const Pose3 sensor = renderer_.sensor_pose(mid_ns);
  const Eigen::Matrix3d& r = sensor.rotation;  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const Vec3 rpy(yaw_of(r), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)), std::atan2(r(2, 1), r(2, 2)));
  std::string line = "{\"revolution\":" + std::to_string(revolution_) +
                     ",\"start_stamp_ns\":" + std::to_string(start_ns_) +
                     ",\"end_stamp_ns\":" + std::to_string(end_ns_) +
                     ",\"box_stamp_ns\":" + std::to_string(mid_ns) + ",\"robot\":" +
                     fmt("{\"x_m\":%.4f,\"y_m\":%.4f,\"yaw_rad\":%.5f}", robot.x_m, robot.y_m, robot.yaw_rad) +
                     ",\"sensor\":{\"position\":" + vec(sensor.translation) +
                     fmt(",\"yaw_pitch_roll_rad\":[%.5f,%.5f,%.5f]}", rpy.x(), rpy.y(), rpy.z());

  auto entry = [&](std::uint32_t id, const char* kind, const char* state, int group,
                   const OrientedBox& world_box) {
    const Stats& st = stats_[id];
    std::string e = "{\"id\":" + std::to_string(id) + ",\"class\":\"" + kind + "\"";
    if (state != nullptr) e += std::string(",\"state\":\"") + state + "\"";
    if (group >= 0) e += ",\"group\":" + std::to_string(group);
    e += ",\"world_box\":" + box_json(world_box) + ",\"sensor_box\":" + box_json(to_sensor(world_box, sensor)) +
         ",\"points\":" + std::to_string(st.points) + ",\"points_box\":";
    e += st.points == 0 ? "null" : "{\"min\":" + vec(st.box.min) + ",\"max\":" + vec(st.box.max) + "}";
    return e + "}";
  };

  line += ",\"people\":[";
  bool first = true;
  const auto& people = world_.people();
  for (std::size_t i = 0; i < people.size(); ++i) {
    const std::uint32_t id = people[i].id;
    if (!world_.person_present(i, t_s) && stats_[id].points == 0) continue;
    const Placement pl = world_.person_placement(i, t_s);
    line += (first ? "" : ",") + entry(id, "person", to_string(pl.activity), people[i].group,
                                      world_.person_box(i, t_s));
    first = false;
  }
  line += "],\"movers\":[";
  first = true;
  const auto& movers = world_.movers();
  for (std::size_t i = 0; i < movers.size(); ++i) {
    const std::uint32_t id = movers[i].id;
    if (!world_.mover_present(i, t_s) && stats_[id].points == 0) continue;
    line += (first ? "" : ",") + entry(id, to_string(movers[i].object_class), nullptr, -1,
                                      world_.mover_box(i, t_s));
    first = false;
  }
  line += "]}\n";
  out_ << line;
  for (const std::uint32_t id : touched_) stats_[id] = Stats{};
  touched_.clear();
  open_ = false;
  ++written_;
}

void TruthWriter::finish() {
  if (open_) close();
}

}  // namespace motl::sim
