#include "scene_mount.hpp"

#include <filesystem>

#include "motl/sim/scene.hpp"

namespace motl::tools {

Eigen::Isometry3f scene_mount(const std::string& scene_path) {
  const sim::MountPose m = sim::load_scene_file(scene_path).vlp16.mount;
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.translate(Eigen::Vector3f(static_cast<float>(m.x_m), static_cast<float>(m.y_m), static_cast<float>(m.z_m)));
  t.rotate(Eigen::AngleAxisf(static_cast<float>(m.yaw_rad), Eigen::Vector3f::UnitZ()) *
           Eigen::AngleAxisf(static_cast<float>(m.pitch_rad), Eigen::Vector3f::UnitY()) *
           Eigen::AngleAxisf(static_cast<float>(m.roll_rad), Eigen::Vector3f::UnitX()));
  return t;
}

std::optional<LaserMount> recording_hokuyo_mount(const std::string& recording_dir) {
  const std::filesystem::path scene = std::filesystem::path(recording_dir) / "scene.yaml";
  if (!std::filesystem::exists(scene)) return std::nullopt;
  const sim::HokuyoSpec spec = sim::load_scene_file(scene.string()).hokuyo;
  if (!spec.enabled) return std::nullopt;
  return LaserMount{spec.mount.x_m, spec.mount.y_m, spec.mount.z_m, spec.mount.yaw_rad};
}

std::optional<CameraMount> recording_xtion_mount(const std::string& recording_dir) {
  const std::filesystem::path scene = std::filesystem::path(recording_dir) / "scene.yaml";
  if (!std::filesystem::exists(scene)) return std::nullopt;
  const sim::MountPose m = sim::load_scene_file(scene.string()).xtion.mount;
  return CameraMount{m.x_m, m.y_m, m.z_m, m.roll_rad, m.pitch_rad, m.yaw_rad};
}

std::optional<Eigen::Isometry3f> recording_mount(const std::string& recording_dir) {
  const std::filesystem::path scene = std::filesystem::path(recording_dir) / "scene.yaml";
  if (!std::filesystem::exists(scene)) return std::nullopt;
  return scene_mount(scene.string());
}

}  // namespace motl::tools
