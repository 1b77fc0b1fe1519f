#include "motl/daemon/perception_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace motl::daemon {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

Eigen::Isometry3f mounting_pose(const DetectionConfig& d) {
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translate(Eigen::Vector3f(static_cast<float>(d.sensor_x_m), static_cast<float>(d.sensor_y_m),
                                 static_cast<float>(d.sensor_z_m)));
  // REP-103 fixed axes: yaw about z, then pitch about y, then roll about x.
  pose.rotate(Eigen::AngleAxisf(static_cast<float>(d.sensor_yaw_deg * kDegToRad), Eigen::Vector3f::UnitZ()) *
              Eigen::AngleAxisf(static_cast<float>(d.sensor_pitch_deg * kDegToRad), Eigen::Vector3f::UnitY()) *
              Eigen::AngleAxisf(static_cast<float>(d.sensor_roll_deg * kDegToRad), Eigen::Vector3f::UnitX()));
  return pose;
}

}  // namespace

LabelMode parse_label_mode(const std::string& text) {
  if (text == "3d-only") return LabelMode::k3dOnly;
  if (text == "3d+2d") return LabelMode::k3dPlus2d;
  if (text == "3d+rgbd") return LabelMode::k3dPlusRgbd;
  if (text == "all") return LabelMode::kAll;
  throw std::invalid_argument("unknown mode '" + text + "' (expected 3d-only, 3d+2d, 3d+rgbd or all)");
}

void set_vlp16_mount(PerceptionOptions& options, const Eigen::Isometry3f& sensor_to_robot) {
  options.detection.detection.height.sensor_to_robot = sensor_to_robot;
  HumanExpertOptions& human = options.tracking.labels.human;
  human.sensor_x_m = sensor_to_robot.translation().x();
  human.sensor_y_m = sensor_to_robot.translation().y();
  human.sensor_z_m = sensor_to_robot.translation().z();
}

PerceptionOptions perception_options(const DaemonConfig& config) {
  PerceptionOptions o;
  const DetectionConfig& d = config.detection;
  HeightFilterOptions& h = o.detection.detection.height;
  set_vlp16_mount(o, mounting_pose(d));  // the height filter and the P-expert's height test
  h.z_min_m = static_cast<float>(d.z_min_m);
  h.z_max_m = static_cast<float>(d.z_max_m);
  h.above_band_m = static_cast<float>(d.above_band_m);
  h.min_range_m = static_cast<float>(d.min_range_m);
  h.max_range_m = static_cast<float>(d.max_range_m);
  AdaptiveClusteringOptions& a = o.detection.detection.clustering;
  a.tolerance_step_m = static_cast<float>(d.tolerance_step_m);
  a.min_cluster_points = d.min_cluster_points;
  a.max_cluster_points = d.max_cluster_points;
  a.merge_ring_splits = d.merge_ring_splits;
  Detection3dOptions& seg = o.detection.detection;
  seg.segmentation = d.segmentation == "adaptive" ? Segmentation::kAdaptive : Segmentation::kSeparated;
  seg.separated_tolerance_step_m = static_cast<float>(d.separated_tolerance_step_m);
  seg.separated_merge_ring_splits = d.separated_merge_ring_splits;
  seg.split.cell_m = static_cast<float>(d.split_cell_m);
  seg.split.min_head_height_m = static_cast<float>(d.split_min_head_height_m);
  seg.split.max_head_width_m = static_cast<float>(d.split_max_head_width_m);
  seg.split.separation_m = static_cast<float>(d.split_separation_m);
  seg.split.head_drop_m = static_cast<float>(d.split_head_drop_m);
  seg.split.max_radius_m = static_cast<float>(d.split_max_radius_m);
  seg.static_map = d.static_map;
  seg.map.cell_m = static_cast<float>(d.static_cell_m);
  seg.map.size_m = static_cast<float>(d.static_size_m);
  seg.map.static_after_s = static_cast<float>(d.static_after_s);
  seg.map.max_evidence_s = static_cast<float>(d.static_max_evidence_s);
  seg.map.decay_per_s = static_cast<float>(d.static_decay_per_s);
  seg.map.height_margin_m = static_cast<float>(d.static_height_margin_m);
  seg.map.top_fall_mps = static_cast<float>(d.static_top_fall_mps);
  h.low_band_m = static_cast<float>(d.low_band_m);  // the paper's clustering ignores it (effective_height_filter)
  seg.low_margin_m = static_cast<float>(d.low_margin_m);
  seg.low_reach_m = static_cast<float>(d.low_reach_m);
  VolumeFilterOptions& v = o.detection.detection.volume;
  v.min_width_m = static_cast<float>(d.min_width_m);
  v.max_width_m = static_cast<float>(d.max_width_m);
  v.min_depth_m = static_cast<float>(d.min_depth_m);
  v.max_depth_m = static_cast<float>(d.max_depth_m);
  v.min_height_m = static_cast<float>(d.min_height_m);
  v.max_height_m = static_cast<float>(d.max_height_m);
  seg.separated_min_thin_side_m = static_cast<float>(d.separated_min_thin_side_m);
  seg.separated_thin_max_across_m = static_cast<float>(d.separated_thin_max_across_m);
  o.detection.negatives_per_revolution = d.negatives_per_revolution;
  o.detection.min_negative_points = d.min_negative_points;
  o.detection.structure_negatives_per_revolution = d.structure_negatives_per_revolution;

  const TrackerConfig& t = config.tracker;
  TrackerOptions& tracker = o.tracking.tracker;
  tracker.filter = t.filter == "ekf" ? FilterType::kEkf : FilterType::kUkf;
  tracker.association = t.association == "greedy" ? AssociationMethod::kGreedy : AssociationMethod::kOptimal;
  tracker.accel_std_x_mps2 = t.accel_std_mps2;
  tracker.accel_std_y_mps2 = t.accel_std_mps2;
  tracker.std_limit_m = t.std_limit_m;
  o.tracking.merge.reorder_window_ns = static_cast<TimeNs>(t.reorder_window_s * 1e9);
  o.tracking.merge.idle_after_ns = static_cast<TimeNs>(t.idle_after_s * 1e9);
  // Room for a whole window of the fastest detector (legs, 40 Hz) with a margin: a bound below
  // that would release frames early exactly when the window is needed.
  o.tracking.merge.max_queued_per_detector =
      std::max<std::size_t>(64, static_cast<std::size_t>(std::ceil(t.reorder_window_s * 100.0)));
  DetectorTrackingOptions& lidar = tracker.detectors[static_cast<std::size_t>(DetectorId::kLidar3d)];
  lidar.model = t.lidar3d_model == "cartesian" ? ObservationModelType::kCartesian : ObservationModelType::kPolar;
  lidar.noise_x = t.lidar3d_noise_x;
  lidar.noise_y = t.lidar3d_noise_y;
  lidar.seq_size = static_cast<int>(t.lidar3d_seq_size);
  lidar.seq_time_s = t.lidar3d_seq_time_s;
  DetectorTrackingOptions& legs = tracker.detectors[static_cast<std::size_t>(DetectorId::kLegs2d)];
  legs.model = ObservationModelType::kCartesian;
  legs.noise_x = legs.noise_y = config.legs.noise_m;
  legs.seq_size = static_cast<int>(config.legs.seq_size);
  legs.seq_time_s = config.legs.seq_time_s;
  DetectorTrackingOptions& body = tracker.detectors[static_cast<std::size_t>(DetectorId::kUpperBodyRgbd)];
  body.model = ObservationModelType::kCartesian;
  body.noise_x = body.noise_y = config.upper_body.noise_m;
  body.seq_size = static_cast<int>(config.upper_body.seq_size);
  body.seq_time_s = config.upper_body.seq_time_s;

  const HokuyoConfig& hk = config.hokuyo;
  o.hokuyo_mount.x_m = hk.mount_x_m;
  o.hokuyo_mount.y_m = hk.mount_y_m;
  o.hokuyo_mount.z_m = hk.mount_z_m;
  o.hokuyo_mount.yaw_rad = hk.mount_yaw_deg * kDegToRad;
  o.legs.segmentation.connection_threshold_m = config.legs.connection_threshold_m;
  o.legs.leg_min_probability = config.legs.min_leg_probability;
  o.legs.leg_pair_separation_m = config.legs.pair_separation_m;
  o.leg_model_path = config.legs.model;

  const XtionConfig& xt = config.xtion;
  o.xtion_mount = CameraMount{xt.mount_x_m, xt.mount_y_m, xt.mount_z_m, 0.0, xt.mount_pitch_deg * kDegToRad,
                              xt.mount_yaw_deg * kDegToRad};
  const UpperBodyConfig& ub = config.upper_body;
  o.upper_body.rois.min_height_m = ub.min_height_m;
  o.upper_body.rois.max_height_m = ub.max_height_m;
  o.upper_body.rois.distance_range_accepted_detections_m = ub.max_distance_m;
  o.upper_body.rois.freespace_threshold = ub.occupancy_threshold;
  o.upper_body.rois.region_size_threshold = static_cast<int>(ub.min_region_bins);
  o.upper_body.evaluation_nms_threshold_lm = ub.max_score;
  o.upper_body.greedy_nms_threshold = ub.max_score;
  o.upper_body.greedy_nms_overlap_threshold = ub.nms_overlap;
  o.upper_body.rois.bins_per_m_x = o.upper_body.rois.bins_per_m_z = ub.bins_per_m;
  o.upper_body.rois.max_depth_m = ub.max_depth_m;
  o.upper_body.rois.inc_width_ratio = ub.roi_width_margin;
  o.upper_body.crop.inc_height_ratio = ub.crop_height_margin;
  o.upper_body.crop.inc_cropped_height_px = static_cast<int>(ub.crop_padding_px);
  o.upper_body.evaluation_stride_px = static_cast<int>(ub.stride_px);
  o.upper_body.evaluation_nr_scales = static_cast<int>(ub.scales);
  o.upper_body.evaluation_scale_stride = ub.scale_step;
  o.upper_body.confidence_full_range_m = ub.full_confidence_range_m;
  o.upper_body_template_path = ub.template_file;

  const LabelsConfig& l = config.labels;
  LabelGeneratorOptions& labels = o.tracking.labels;
  labels.mode = parse_label_mode(l.mode);
  labels.sigma_t = l.sigma_t;
  labels.probability_clamp = l.probability_clamp;
  labels.motion_veto_probability = l.motion_veto_probability;
  labels.human.min_path_m = l.human_min_path_m;
  labels.human.min_speed_mps = l.human_min_speed_mps;
  labels.human.max_speed_mps = l.human_max_speed_mps;
  labels.human.min_in_range_fraction = l.human_min_in_range_fraction;
  labels.human.min_extent_m = l.human_min_extent_m;
  labels.human.min_height_m = l.human_min_height_m;
  labels.human.max_short_share = l.human_max_short_share;
  labels.human.max_structure_share = l.human_max_structure_share;
  labels.human.structure_as_negatives = l.human_structure_as_negatives;
  labels.human.positives_reach_height = l.human_positives_reach_height;
  labels.human.positives_without_structure = l.human_positives_without_structure;
  labels.human.positives_min_side_m = l.human_positives_min_side_m;
  labels.human.positives_off_static_map = l.human_positives_off_static_map;
  labels.human.positives_min_thickness_m = l.human_positives_min_thickness_m;
  labels.human.positives_below_top_beam = l.human_positives_below_top_beam;
  labels.min_static_detections = l.min_static_detections;
  labels.min_static_share = l.min_static_share;
  labels.evidence = l.evidence == "sum" ? EvidenceRule::kSum : EvidenceRule::kMean;
  labels.require_motion = l.require_motion;
  labels.static_expert.enabled = l.static_negatives;
  labels.static_expert.max_extent_m = l.static_max_extent_m;
  labels.static_expert.max_speed_mps = l.static_max_speed_mps;
  labels.static_expert.min_duration_s = l.static_min_duration_s;
  labels.static_expert.max_probability = l.static_max_probability;
  labels.sampling.interval_s = l.sample_interval_s;
  labels.sampling.max_samples = l.max_samples_per_trajectory;

  const LearnerConfig& n = config.learner;
  LearnerThreadOptions& learner = o.learner;
  learner.learner.batch_positives = n.batch_positives;
  learner.learner.batch_negatives = n.batch_negatives;
  learner.learner.max_iterations = n.max_iterations;
  learner.learner.max_samples = n.max_samples;
  learner.learner.validation_per_class = n.validation_per_class;
  learner.learner.halt_on_stability = n.halt_on_stability;
  learner.learner.stability_min_growth = n.stability_min_growth;
  learner.learner.pace_negatives = n.pace_negatives;
  learner.learner.pace_slack = n.pace_slack;
  learner.learner.svm.c = n.svm_c;
  learner.learner.svm.gamma = n.svm_gamma;
  learner.learner.svm.grid.enabled = n.grid_search;
  learner.queue_capacity = n.queue_capacity;
  learner.save_every_samples = n.save_every_samples;
  learner.idle_priority = n.idle_priority;
  learner.training_hold = std::chrono::milliseconds(static_cast<std::int64_t>(n.test_training_hold_s * 1000.0));
  return o;
}

}  // namespace motl::daemon
