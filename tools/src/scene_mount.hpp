#pragma once
// The VLP-16 mounting pose of a scene (or of a recording, which keeps its scene as scene.yaml),
// as the height filter's sensor_to_robot: the tools evaluate a recording with the pose it was
// rendered with, unless the configuration sets detection.sensor_* explicitly.

#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "motl/core/depth_image.hpp"
#include "motl/core/leg_detector.hpp"
#include "motl/sim/scene.hpp"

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

// A recording's sensor mounts on base_link (REP-103; the Xtion's is its body frame, x forward, as
// a scene's xtion.mount). From DIR/scene.yaml (a simulated recording: the VLP-16's, the Hokuyo's
// and the Xtion's when the scene enables them) or DIR/mounts.yaml (`motl bag import`: from the
// bag's tf_static). The recording_*_mount functions above read mounts.yaml when there is no scene.
struct RecordingMounts {
  std::optional<sim::MountPose> vlp16, hokuyo, xtion;
};
RecordingMounts read_recording_mounts(const std::string& recording_dir);
// DIR/mounts.yaml with the mounts that are set (none: the file is removed).
void write_recording_mounts(const std::string& recording_dir, const RecordingMounts& mounts);

// p_base = T · p_sensor of a mount; a pose of a transform (rotation as yaw·pitch·roll).
Eigen::Isometry3d mount_transform(const sim::MountPose& m);
sim::MountPose mount_pose(const Eigen::Isometry3d& t);

}  // namespace motl::tools
