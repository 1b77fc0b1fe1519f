#pragma once
// The VLP-16 mounting pose of a scene (or of a recording, which keeps its scene as scene.yaml),
// as the height filter's sensor_to_robot: the tools evaluate a recording with the pose it was
// rendered with, unless the configuration sets detection.sensor_* explicitly.

#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "motl/core/depth_image.hpp"
#include "motl/core/leg_detector.hpp"

namespace motl::tools {

// p_robot = mount · p_sensor (REP-103: R = Rz(yaw)·Ry(pitch)·Rx(roll)). Throws on a bad scene.
Eigen::Isometry3f scene_mount(const std::string& scene_path);

// The Hokuyo's mount of DIR/scene.yaml (the scan plane's yaw; roll and pitch are taken as 0),
// or nothing without a scene or when the scene has no Hokuyo.
std::optional<LaserMount> recording_hokuyo_mount(const std::string& recording_dir);

// The Xtion's mount of DIR/scene.yaml, or nothing without a scene.
std::optional<CameraMount> recording_xtion_mount(const std::string& recording_dir);

// The mount of DIR/scene.yaml, or nothing when the recording has no scene (a real capture).
std::optional<Eigen::Isometry3f> recording_mount(const std::string& recording_dir);

}  // namespace motl::tools
