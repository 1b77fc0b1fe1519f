#pragma once
// From the validated configuration to the typed options of the learning loop's components.
// Pure; thread-compatible.

#include "motl/core/leg_detector.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "motl/daemon/config.hpp"
#include "motl/daemon/learner_thread.hpp"
#include "motl/daemon/perception_stages.hpp"

namespace motl::daemon {

struct PerceptionOptions {
  Detection3dStageOptions detection;
  TrackingStageOptions tracking;
  LearnerThreadOptions learner;
  // The 2D leg detector (used when the label mode includes the legs).
  LegDetectorOptions legs;
  LaserMount hokuyo_mount;
  std::string leg_model_path;  // empty = the shipped model
  // The RGB-D upper-body detector (used when the label mode includes it).
  UpperBodyDetectorOptions upper_body;
  CameraMount xtion_mount;
  std::string upper_body_template_path;  // empty = the shipped template
};

PerceptionOptions perception_options(const DaemonConfig& config);

// Places the VLP-16 on the robot: the height filter's transform and the P-expert's height test
// (HumanExpertOptions::sensor_*) follow the same mount.
void set_vlp16_mount(PerceptionOptions& options, const Eigen::Isometry3f& sensor_to_robot);

// "3d-only" -> LabelMode::k3dOnly, ... Throws std::invalid_argument on other text.
LabelMode parse_label_mode(const std::string& text);

}  // namespace motl::daemon
