#include "scene_mount.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "motl/sim/scene.hpp"

namespace motl::tools {

namespace {

namespace fs = std::filesystem;

const char* const kSensors[] = {"vlp16", "hokuyo", "xtion"};

std::optional<sim::MountPose>& slot(RecordingMounts& m, int i) { return i == 0 ? m.vlp16 : i == 1 ? m.hokuyo : m.xtion; }

Eigen::Isometry3f to_float(const sim::MountPose& m) {
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.translate(Eigen::Vector3f(static_cast<float>(m.x_m), static_cast<float>(m.y_m), static_cast<float>(m.z_m)));
  t.rotate(Eigen::AngleAxisf(static_cast<float>(m.yaw_rad), Eigen::Vector3f::UnitZ()) *
           Eigen::AngleAxisf(static_cast<float>(m.pitch_rad), Eigen::Vector3f::UnitY()) *
           Eigen::AngleAxisf(static_cast<float>(m.roll_rad), Eigen::Vector3f::UnitX()));
  return t;
}

}  // namespace

Eigen::Isometry3f scene_mount(const std::string& scene_path) { return to_float(sim::load_scene_file(scene_path).vlp16.mount); }

RecordingMounts read_recording_mounts(const std::string& recording_dir) {
  RecordingMounts m;
  const fs::path scene = fs::path(recording_dir) / "scene.yaml";
  if (fs::exists(scene)) {
    const sim::Scene s = sim::load_scene_file(scene.string());
    m.vlp16 = s.vlp16.mount;
    if (s.hokuyo.enabled) m.hokuyo = s.hokuyo.mount;
    if (s.xtion.enabled) m.xtion = s.xtion.mount;
    return m;
  }
  const fs::path file = fs::path(recording_dir) / "mounts.yaml";
  if (!fs::exists(file)) return m;
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    for (int i = 0; i < 3; ++i) {
      const YAML::Node n = root[kSensors[i]];
      if (!n) continue;
      sim::MountPose p;
      p.x_m = n["x_m"].as<double>();
      p.y_m = n["y_m"].as<double>();
      p.z_m = n["z_m"].as<double>();
      p.roll_rad = n["roll_rad"].as<double>();
      p.pitch_rad = n["pitch_rad"].as<double>();
      p.yaw_rad = n["yaw_rad"].as<double>();
      slot(m, i) = p;
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return m;
}

void write_recording_mounts(const std::string& recording_dir, const RecordingMounts& mounts) {
  const fs::path file = fs::path(recording_dir) / "mounts.yaml";
  RecordingMounts m = mounts;
  std::string text = "# The sensors' mounts on base_link (REP-103; metres, radians, rotation yaw-pitch-roll; the xtion's\n"
                     "# is its body frame, x forward), from the bag's tf (motl bag import).\n";
  bool any = false;
  char line[512];
  for (int i = 0; i < 3; ++i) {
    const std::optional<sim::MountPose>& p = slot(m, i);
    if (!p) continue;
    any = true;
    std::snprintf(line, sizeof line,
                  "%s: {x_m: %.17g, y_m: %.17g, z_m: %.17g, roll_rad: %.17g, pitch_rad: %.17g, yaw_rad: %.17g}\n",
                  kSensors[i], p->x_m, p->y_m, p->z_m, p->roll_rad, p->pitch_rad, p->yaw_rad);
    text += line;
  }
  std::error_code ec;
  if (!any) {
    fs::remove(file, ec);
    return;
  }
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

Eigen::Isometry3d mount_transform(const sim::MountPose& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(m.x_m, m.y_m, m.z_m));
  t.rotate(Eigen::AngleAxisd(m.yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(m.pitch_rad, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(m.roll_rad, Eigen::Vector3d::UnitX()));
  return t;
}

sim::MountPose mount_pose(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.rotation();
  sim::MountPose m;
  m.x_m = t.translation().x();
  m.y_m = t.translation().y();
  m.z_m = t.translation().z();
  m.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  m.pitch_rad = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  m.roll_rad = std::atan2(r(2, 1), r(2, 2));
  return m;
}

std::optional<LaserMount> recording_hokuyo_mount(const std::string& recording_dir) {
  const std::optional<sim::MountPose> m = read_recording_mounts(recording_dir).hokuyo;
  if (!m) return std::nullopt;
  return LaserMount{m->x_m, m->y_m, m->z_m, m->yaw_rad};
}

std::optional<CameraMount> recording_xtion_mount(const std::string& recording_dir) {
  const fs::path scene = fs::path(recording_dir) / "scene.yaml";
  // A scene's camera mount applies whether or not the scene enables the camera (`motl sim --xtion`).
  const std::optional<sim::MountPose> m =
      fs::exists(scene) ? std::optional<sim::MountPose>(sim::load_scene_file(scene.string()).xtion.mount)
                        : read_recording_mounts(recording_dir).xtion;
  if (!m) return std::nullopt;
  return CameraMount{m->x_m, m->y_m, m->z_m, m->roll_rad, m->pitch_rad, m->yaw_rad};
}

std::optional<Eigen::Isometry3f> recording_mount(const std::string& recording_dir) {
  const std::optional<sim::MountPose> m = read_recording_mounts(recording_dir).vlp16;
  if (!m) return std::nullopt;
  return to_float(*m);
}

}  // namespace motl::tools
