// Scene file -> Scene. The format is documented in tools/sim/FORMATS.md.

#include <fstream>
#include <sstream>

#include "motl/sim/scene.hpp"
#include "yaml_reader.hpp"

namespace motl::sim {
namespace {

using detail::fail;
using detail::YamlMap;

std::string index_path(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// Iterates a list-valued key; absent keys are an empty list.
template <typename F>
void for_each_item(YamlMap& map, const char* key, F&& body) {
  const YAML::Node list = map.child(key);
  if (!list) return;
  if (!list.IsSequence()) fail(map.source(), list.Mark(), map.child_path(key), "expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    body(list[i], index_path(map.child_path(key), i));
  }
}

StaticSpec parse_static(const YAML::Node& node, const std::string& path, const std::string& src) {
  YamlMap m(node, path, &src);
  StaticSpec s;
  const std::string type = m.text("type", "");
  struct KindName {
    const char* name;
    StaticKind kind;
    ObjectClass cls;
  };
  static const KindName kKinds[] = {
      {"wall", StaticKind::kWall, ObjectClass::kWall},
      {"pillar", StaticKind::kPillar, ObjectClass::kPillar},
      {"box", StaticKind::kBox, ObjectClass::kFurniture},
      {"table", StaticKind::kTable, ObjectClass::kFurniture},
      {"bench", StaticKind::kBench, ObjectClass::kFurniture},
      {"chair", StaticKind::kChair, ObjectClass::kFurniture},
      {"bin", StaticKind::kBin, ObjectClass::kClutter},
      {"plant", StaticKind::kPlant, ObjectClass::kClutter},
  };
  bool found = false;
  for (const KindName& k : kKinds) {
    if (type == k.name) {
      s.kind = k.kind;
      s.object_class = k.cls;
      found = true;
    }
  }
  if (!found) {
    fail(src, m.mark(), m.child_path("type"),
         "expected one of wall, pillar, box, table, bench, chair, bin, plant; got '" + type + "'");
  }
  s.name = m.text("name", "");
  s.reflectivity = m.number("reflectivity", s.reflectivity, 0.0, 255.0);
  switch (s.kind) {
    case StaticKind::kWall:
      s.at = m.xy("from");
      s.to = m.xy("to");
      s.height_m = m.number("height_m", 3.0, 0.05, 50.0);
      s.thickness_m = m.number("thickness_m", 0.2, 0.01, 5.0);
      break;
    case StaticKind::kPillar:
    case StaticKind::kBin:
    case StaticKind::kPlant: {
      const double default_h = s.kind == StaticKind::kPillar ? 4.0 : s.kind == StaticKind::kBin ? 0.9 : 1.3;
      const double default_r = s.kind == StaticKind::kPillar ? 0.3 : s.kind == StaticKind::kBin ? 0.25 : 0.35;
      s.at = m.xy("at");
      s.radius_m = m.number("radius_m", default_r, 0.02, 10.0);
      s.height_m = m.number("height_m", default_h, 0.05, 50.0);
      break;
    }
    case StaticKind::kBox:
    case StaticKind::kTable:
    case StaticKind::kBench:
    case StaticKind::kChair: {
      const bool bench = s.kind == StaticKind::kBench;
      const bool chair = s.kind == StaticKind::kChair;
      s.at = m.xy("at");
      s.yaw_rad = m.angle_deg("yaw_deg", 0.0);
      s.length_m = m.number("length_m", bench ? 1.8 : chair ? 0.45 : 1.0, 0.05, 100.0);
      s.width_m = m.number("width_m", bench || chair ? 0.45 : 0.6, 0.05, 100.0);
      s.height_m = m.number("height_m", bench || chair ? 0.45 : 0.75, 0.05, 20.0);
      if (bench) s.seats = m.integer("seats", 0, 1, 20);
      if (s.kind == StaticKind::kBox) {
        const std::string cls = m.text("class", "furniture");
        if (cls == "furniture") {
          s.object_class = ObjectClass::kFurniture;
        } else if (cls == "clutter") {
          s.object_class = ObjectClass::kClutter;
        } else if (cls == "wall") {
          s.object_class = ObjectClass::kWall;
        } else {
          fail(src, m.mark(), m.child_path("class"),
               "expected furniture, clutter or wall; got '" + cls + "'");
        }
      }
      break;
    }
  }
  m.finish();
  return s;
}

BodySpec parse_body(YamlMap& parent) {
  BodySpec b;
  const YAML::Node n = parent.child("body");
  if (!n) return b;
  YamlMap m(n, parent.child_path("body"), &parent.source());
  b.height_m = m.number("height_m", -1.0, 1.5, 1.95);
  b.width_scale = m.number("width_scale", -1.0, 0.7, 1.4);
  b.top_reflectivity = m.number("top_reflectivity", -1.0, 0.0, 255.0);
  b.bottom_reflectivity = m.number("bottom_reflectivity", -1.0, 0.0, 255.0);
  b.skin_reflectivity = m.number("skin_reflectivity", -1.0, 0.0, 255.0);
  m.finish();
  return b;
}

PlanStep parse_step(const YAML::Node& node, const std::string& path, const std::string& src) {
  YamlMap m(node, path, &src);
  PlanStep step;
  int kinds = 0;
  if (m.has("walk")) {
    step.kind = PlanStep::Kind::kWalk;
    step.waypoints = m.xy_list("walk", 1);
    ++kinds;
  }
  if (m.has("stand")) {
    step.kind = PlanStep::Kind::kStand;
    step.duration_s = m.number("stand", 0.0, 0.0, 1e6);
    ++kinds;
  }
  if (m.has("sit")) {
    step.kind = PlanStep::Kind::kSit;
    step.seat = m.text("sit", "");
    step.duration_s = m.required_number("for_s", 0.0, 1e6);
    ++kinds;
  }
  if (m.has("leave")) {
    step.kind = PlanStep::Kind::kLeave;
    if (!m.boolean("leave", true)) fail(src, m.mark(), path, "'leave' must be true");
    ++kinds;
  }
  if (kinds != 1) {
    fail(src, m.mark(), path,
         "a plan step is exactly one of {walk: [[x,y],...]}, {stand: SECONDS}, "
         "{sit: SEAT, for_s: SECONDS}, {leave: true}");
  }
  m.finish();
  return step;
}

PersonSpec parse_person(const YAML::Node& node, const std::string& path, const std::string& src) {
  YamlMap m(node, path, &src);
  PersonSpec p;
  p.name = m.text("name", "");
  p.members = m.integer("members", 1, 1, 8);
  p.spacing_m = m.number("spacing_m", p.spacing_m, 0.3, 3.0);
  p.start_s = m.number("start_s", 0.0, 0.0, 1e7);
  p.start = m.xy("start");
  p.speed_mps = m.number("speed_mps", p.speed_mps, 0.2, 3.0);
  p.repeat = m.boolean("repeat", false);
  for_each_item(m, "plan", [&](const YAML::Node& n, const std::string& item_path) {
    p.plan.push_back(parse_step(n, item_path, src));
  });
  p.body = parse_body(m);
  m.finish();
  return p;
}

void parse_crowd(YamlMap& parent, CrowdSpec& c) {
  const YAML::Node n = parent.child("crowd");
  if (!n) return;
  YamlMap m(n, "crowd", &parent.source());
  c.initial = m.integer("initial", c.initial, 0, 1000);
  c.arrivals_per_min = m.number("arrivals_per_min", c.arrivals_per_min, 0.0, 600.0);
  c.max_present = m.integer("max_present", c.max_present, 0, 1000);
  c.entrances = m.xy_list("entrances", 1);
  c.destinations = m.xy_list("destinations", 1);
  c.jitter_m = m.number("jitter_m", c.jitter_m, 0.0, 20.0);
  c.visits = m.range("visits", c.visits, 1, 100);
  c.stand_probability = m.number("stand_probability", c.stand_probability, 0.0, 1.0);
  c.sit_probability = m.number("sit_probability", c.sit_probability, 0.0, 1.0);
  c.stand_s = m.range("stand_s", c.stand_s, 0.0, 1e5);
  c.sit_s = m.range("sit_s", c.sit_s, 0.0, 1e5);
  c.speed_mps = m.range("speed_mps", c.speed_mps, 0.2, 3.0);
  c.group_probability = m.number("group_probability", c.group_probability, 0.0, 1.0);
  if (c.stand_probability + c.sit_probability > 1.0) {
    fail(parent.source(), m.mark(), "crowd", "stand_probability + sit_probability exceeds 1");
  }
  m.finish();
}

MoverSpec parse_mover(const YAML::Node& node, const std::string& path, const std::string& src) {
  YamlMap m(node, path, &src);
  MoverSpec v;
  const std::string type = m.text("type", "");
  if (type == "trolley") {
    v.object_class = ObjectClass::kTrolley;
  } else if (type == "cleaning_machine") {
    v.object_class = ObjectClass::kCleaningMachine;
    v.speed_mps = 0.7;
    v.pusher = false;
  } else {
    fail(src, m.mark(), m.child_path("type"),
         "expected trolley or cleaning_machine; got '" + type + "'");
  }
  v.name = m.text("name", "");
  v.path = m.xy_list("path", 2);
  v.speed_mps = m.number("speed_mps", v.speed_mps, 0.05, 5.0);
  v.turn_rate_rad_s = m.angle_deg("turn_rate_deg_s", v.turn_rate_rad_s);
  if (v.turn_rate_rad_s <= 0.0) fail(src, m.mark(), path, "turn_rate_deg_s must be positive");
  v.loop = m.boolean("loop", v.loop);
  v.start_s = m.number("start_s", 0.0, 0.0, 1e7);
  if (v.object_class == ObjectClass::kTrolley) v.pusher = m.boolean("pusher", v.pusher);
  v.reflectivity = m.number("reflectivity", v.reflectivity, 0.0, 255.0);
  m.finish();
  return v;
}

void parse_robot(YamlMap& parent, RobotSpec& r) {
  const YAML::Node n = parent.child("robot");
  if (!n) return;
  YamlMap m(n, "robot", &parent.source());
  r.path = m.xy_list("path", 1);
  r.speed_mps = m.number("speed_mps", r.speed_mps, 0.0, 3.0);
  r.turn_rate_rad_s = m.angle_deg("turn_rate_deg_s", r.turn_rate_rad_s);
  if (r.turn_rate_rad_s <= 0.0) fail(parent.source(), m.mark(), "robot", "turn_rate_deg_s must be positive");
  r.loop = m.boolean("loop", r.loop);
  r.start_yaw_rad = m.angle_deg("start_yaw_deg", r.start_yaw_rad);
  m.finish();
}

void parse_mount(YamlMap& sensor, MountPose& mount) {
  const YAML::Node n = sensor.child("mount");
  if (!n) return;
  YamlMap mm(n, sensor.child_path("mount"), &sensor.source());
  mount.x_m = mm.number("x_m", mount.x_m, -5.0, 5.0);
  mount.y_m = mm.number("y_m", mount.y_m, -5.0, 5.0);
  mount.z_m = mm.number("z_m", mount.z_m, 0.05, 5.0);
  mount.roll_rad = mm.angle_deg("roll_deg", mount.roll_rad);
  mount.pitch_rad = mm.angle_deg("pitch_deg", mount.pitch_rad);
  mount.yaw_rad = mm.angle_deg("yaw_deg", mount.yaw_rad);
  mm.finish();
}

void parse_vlp16(YamlMap& parent, Vlp16Spec& v) {
  const YAML::Node n = parent.child("vlp16");
  if (!n) return;
  YamlMap m(n, "vlp16", &parent.source());
  parse_mount(m, v.mount);
  v.rpm = m.number("rpm", v.rpm, 300.0, 1200.0);
  const std::string mode = m.text("return_mode", "strongest");
  if (mode != "strongest" && mode != "dual") {
    fail(parent.source(), m.mark(), "vlp16.return_mode", "expected strongest or dual; got '" + mode + "'");
  }
  v.dual_return = mode == "dual";
  v.range_noise_m = m.number("range_noise_m", v.range_noise_m, 0.0, 1.0);
  v.dropout_probability = m.number("dropout_probability", v.dropout_probability, 0.0, 1.0);
  v.max_range_m = m.number("max_range_m", v.max_range_m, 1.0, 130.0);
  v.min_range_m = m.number("min_range_m", v.min_range_m, 0.0, 10.0);
  v.reflectivity_noise = m.number("reflectivity_noise", v.reflectivity_noise, 0.0, 50.0);
  v.start_azimuth_deg = m.number("start_azimuth_deg", v.start_azimuth_deg, 0.0, 360.0);
  m.finish();
}

void parse_hokuyo(YamlMap& parent, HokuyoSpec& h) {
  const YAML::Node n = parent.child("hokuyo");
  if (!n) return;
  YamlMap m(n, "hokuyo", &parent.source());
  h.enabled = m.boolean("enabled", h.enabled);
  parse_mount(m, h.mount);
  h.range_noise_m = m.number("range_noise_m", h.range_noise_m, 0.0, 1.0);
  h.dropout_probability = m.number("dropout_probability", h.dropout_probability, 0.0, 1.0);
  h.intensity_noise = m.number("intensity_noise", h.intensity_noise, 0.0, 10000.0);
  h.max_range_m = m.number("max_range_m", h.max_range_m, 0.1, 60.0);
  h.uptime_s = m.number("uptime_s", h.uptime_s, -1.0, 1e7);
  h.clock_drift_ppm = m.number("clock_drift_ppm", h.clock_drift_ppm, -1000.0, 1000.0);
  h.transport_delay_ms = m.number("transport_delay_ms", h.transport_delay_ms, 0.0, 1000.0);
  h.transport_jitter_ms = m.number("transport_jitter_ms", h.transport_jitter_ms, 0.0, 100.0);
  m.finish();
}

void parse_xtion(YamlMap& parent, XtionSpec& x) {
  const YAML::Node n = parent.child("xtion");
  if (!n) return;
  YamlMap m(n, "xtion", &parent.source());
  x.enabled = m.boolean("enabled", x.enabled);
  parse_mount(m, x.mount);
  x.width = m.integer("width", x.width, 16, 1280);
  x.height = m.integer("height", x.height, 16, 1024);
  x.fps = m.integer("fps", x.fps, 1, 60);
  x.hfov_rad = m.angle_deg("hfov_deg", x.hfov_rad);
  x.vfov_rad = m.angle_deg("vfov_deg", x.vfov_rad);
  if (!(x.hfov_rad > 0.0 && x.hfov_rad < kPi)) {
    fail(parent.source(), m.mark(), "xtion.hfov_deg", "must be within (0, 180)");
  }
  if (!(x.vfov_rad > 0.0 && x.vfov_rad < kPi)) {
    fail(parent.source(), m.mark(), "xtion.vfov_deg", "must be within (0, 180)");
  }
  x.min_range_m = m.number("min_range_m", x.min_range_m, 0.1, 20.0);
  x.max_range_m = m.number("max_range_m", x.max_range_m, 0.2, 20.0);
  if (x.max_range_m <= x.min_range_m) {
    fail(parent.source(), m.mark(), "xtion.max_range_m", "must be greater than min_range_m");
  }
  x.depth_noise_per_m = m.number("depth_noise_per_m", x.depth_noise_per_m, 0.0, 0.1);
  x.edge_threshold_m = m.number("edge_threshold_m", x.edge_threshold_m, 0.001, 10.0);
  x.edge_hole_probability = m.number("edge_hole_probability", x.edge_hole_probability, 0.0, 1.0);
  x.ray_step = m.integer("ray_step", x.ray_step, 1, 16);
  x.uptime_s = m.number("uptime_s", x.uptime_s, -1.0, 1e7);
  x.clock_drift_ppm = m.number("clock_drift_ppm", x.clock_drift_ppm, -1000.0, 1000.0);
  x.transport_delay_ms = m.number("transport_delay_ms", x.transport_delay_ms, 0.0, 1000.0);
  x.transport_jitter_ms = m.number("transport_jitter_ms", x.transport_jitter_ms, 0.0, 100.0);
  m.finish();
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source_name, e.mark, "", e.msg);
  }
  if (!root || root.IsNull()) fail(source_name, YAML::Mark::null_mark(), "", "empty scene file");
  Scene s;
  YamlMap m(root, "", &source_name);
  s.name = m.text("name", "");
  if (const YAML::Node floor = m.child("floor")) {
    YamlMap f(floor, "floor", &source_name);
    s.floor_reflectivity = f.number("reflectivity", s.floor_reflectivity, 0.0, 255.0);
    f.finish();
  }
  if (const YAML::Node ceiling = m.child("ceiling")) {
    YamlMap c(ceiling, "ceiling", &source_name);
    s.ceiling_z_m = c.required_number("z_m", 1.0, 100.0);
    s.ceiling_reflectivity = c.number("reflectivity", s.ceiling_reflectivity, 0.0, 255.0);
    c.finish();
  }
  if (const YAML::Node geo = m.child("geo")) {
    YamlMap g(geo, "geo", &source_name);
    s.latitude_deg = g.number("latitude_deg", s.latitude_deg, -90.0, 90.0);
    s.longitude_deg = g.number("longitude_deg", s.longitude_deg, -180.0, 180.0);
    g.finish();
  }
  for_each_item(m, "statics", [&](const YAML::Node& n, const std::string& path) {
    s.statics.push_back(parse_static(n, path, source_name));
  });
  for_each_item(m, "people", [&](const YAML::Node& n, const std::string& path) {
    s.people.push_back(parse_person(n, path, source_name));
  });
  parse_crowd(m, s.crowd);
  for_each_item(m, "movers", [&](const YAML::Node& n, const std::string& path) {
    s.movers.push_back(parse_mover(n, path, source_name));
  });
  parse_robot(m, s.robot);
  if (s.robot.path.empty()) s.robot.path.push_back({0.0, 0.0});
  parse_vlp16(m, s.vlp16);
  parse_hokuyo(m, s.hokuyo);
  parse_xtion(m, s.xtion);
  m.finish();
  return s;
}

Scene load_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path);
}

}  // namespace motl::sim
