#pragma once
// motld's configuration: one typed options struct per component, defaults in code. YAML (a file
// plus `--set KEY=VALUE` overrides) is parsed and validated once, here, at the edge; everything
// downstream receives these structs. README.md documents every key.
//
// Pure functions over values: thread-compatible.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "motl/drivers/ros_bag.hpp"

namespace motl::daemon {

struct Vlp16Config {
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 2368;           // data packets; 0 = an ephemeral port (tests)
  std::uint16_t position_port = 8308;  // position packets; 0 = do not listen
  std::string multicast_group;         // joined on both sockets when set
  std::string sender;                  // accept only this sender IPv4 address when set
  std::int64_t rcvbuf_bytes = 4 * 1024 * 1024;  // requested SO_RCVBUF, capped by net.core.rmem_max
  std::uint32_t queue_capacity = 4096;          // packets between receiver and assembly (≈5 s)
  double cut_azimuth_deg = 180.0;               // where one revolution ends and the next begins
};

struct StatusConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 9468;  // HTTP GET /status; 0 = pick a free port and log it
  double log_interval_s = 5.0;  // one statistics line per interval
  std::uint32_t max_connections = 32;  // served at once; more are answered 503
  double client_timeout_s = 2.0;       // a whole request and its answer, per client
  std::uint32_t max_viewers = 24;      // live view streams (GET /live) at once, within max_connections
  std::uint32_t view_points = 4000;    // VLP-16 points per live view frame (decimated)
};

struct LogConfig {
  std::string level = "info";  // trace, debug, info, warn, error, critical, off
};

// 3D detection (Detection3dStageOptions). The sensor's mounting pose on the robot base.
struct DetectionConfig {
  double sensor_x_m = 0.0, sensor_y_m = 0.0, sensor_z_m = 0.8;
  double sensor_roll_deg = 0.0, sensor_pitch_deg = 0.0, sensor_yaw_deg = 0.0;
  double z_min_m = 0.2, z_max_m = 2.0;         // robot frame, points kept between
  double above_band_m = 2.0;                   // returns just above z_max_m looked at per cluster; 0: off
  double min_range_m = 0.4, max_range_m = 40.0;
  double tolerance_step_m = 0.1;               // ring i clusters with (i+1)·step
  std::uint32_t min_cluster_points = 5, max_cluster_points = 30000;
  bool merge_ring_splits = false;              // join clusters a ring boundary cut in two
  std::string segmentation = "separated";      // separated | adaptive (the paper's)
  double separated_tolerance_step_m = 0.15;    // separated: the clustering's step and ring merge
  bool separated_merge_ring_splits = true;
  double split_cell_m = 0.1;                   // separated: head peaks of a height map
  double split_min_head_height_m = 0.9;
  double split_max_head_width_m = 0.6;
  double split_separation_m = 0.35;
  double split_head_drop_m = 0.1;
  double split_max_radius_m = 0.5;
  bool static_map = true;                      // separated: static structure in the odometry frame
  double static_cell_m = 0.1;
  double static_size_m = 80.0;
  double static_after_s = 5.0;
  double static_max_evidence_s = 10.0;
  double static_decay_per_s = 0.3;
  double static_height_margin_m = 0.05;
  double static_top_fall_mps = 0.02;
  double low_band_m = 0.15;                    // separated: the feet below z_min_m given back
  double low_margin_m = 0.1;
  double low_reach_m = 0.5;
  double min_width_m = 0.2, max_width_m = 1.0;  // human volume filter
  double min_depth_m = 0.2, max_depth_m = 1.0;
  double min_height_m = 0.2, max_height_m = 2.0;
  double separated_min_thin_side_m = 0.1;      // separated: one side may be this thin (0: off)
  double separated_thin_max_across_m = 0.6;    // separated: ... when the other is at most this
  std::uint32_t negatives_per_revolution = 4;
  std::uint32_t min_negative_points = 10;
  std::uint32_t structure_negatives_per_revolution = 0;  // human-sized clusters on static structure
  std::uint32_t queue_capacity = 4;            // revolutions waiting for detection
};

// The tracker (TrackerOptions); lidar3d_* is the 3D detector's observation model.
struct TrackerConfig {
  std::string filter = "ukf";                  // ukf | ekf
  std::string association = "optimal";         // optimal | greedy
  double accel_std_mps2 = 1.4;
  double std_limit_m = 1.0;
  std::string lidar3d_model = "polar";         // polar | cartesian
  double lidar3d_noise_x = 0.1, lidar3d_noise_y = 0.1;  // polar: rad, m; cartesian: m, m
  std::uint32_t lidar3d_seq_size = 4;
  double lidar3d_seq_time_s = 0.3;
  std::uint32_t queue_capacity = 16;           // detection frames waiting for the tracker
  double reorder_window_s = 1.0;               // merging the detectors' frames: longest wait (data time)
  double idle_after_s = 2.0;                   // a detector this far behind holds nothing back
};

// The label generator (LabelGeneratorOptions).
struct LabelsConfig {
  std::string mode = "3d-only";                // 3d-only | 3d+2d | 3d+rgbd | all
  double sigma_t = 0.7;
  double probability_clamp = 0.99;
  double motion_veto_probability = 0.3;
  double human_min_path_m = 3.0, human_min_speed_mps = 0.3, human_max_speed_mps = 1.8;
  double human_min_in_range_fraction = 0.5;
  double human_min_extent_m = 1.0;             // 0: the paper's P-expert
  double human_min_height_m = 1.5;             // P-expert: as tall as a walking adult; 0: off
  double human_max_short_share = 0.3;          // ... the share of provably shorter frames allowed
  double human_max_structure_share = 0.2;      // P-expert: frames with structure going on up; 0: off
  bool human_structure_as_negatives = false;   // ... the structure frames of such movers: negatives
  bool human_positives_reach_height = true;    // positives: frames whose cluster reached adult height
  bool human_positives_without_structure = true;  // ... and without structure right above
  double human_positives_min_side_m = 0.2;     // ... and at least this on both horizontal sides
  bool human_positives_off_static_map = true;  // ... and off the static map
  double human_positives_min_thickness_m = 0.03;  // ... and not flat (RMS from a vertical plane)
  bool human_positives_below_top_beam = false;     // ... and their top not cut by the highest beam
  std::uint32_t min_static_detections = 10;    // multisensor: static-detector detections needed
  double min_static_share = 0.2;               // ... and their share of the trajectory's detections
  std::string evidence = "mean";               // mean | sum (the paper's product over every detection)
  bool require_motion = true;                  // 3d-only: the motion test stays on after iteration 0
  bool static_negatives = true;                // N-expert negatives (static, rejected by the classifier)
  double static_max_extent_m = 0.3, static_max_speed_mps = 0.45, static_min_duration_s = 3.0;
  double static_max_probability = 0.3;
  double sample_interval_s = 1.0;              // at most one sample per trajectory per interval (0: all)
  std::uint32_t max_samples_per_trajectory = 30;  // 0: no bound
};

// Batch incremental training (LearnerThreadOptions).
struct LearnerConfig {
  std::uint32_t batch_positives = 300, batch_negatives = 300;
  std::uint32_t max_iterations = 10;
  std::uint32_t max_samples = 6000;
  std::uint32_t validation_per_class = 300;
  bool halt_on_stability = true;
  double stability_min_growth = 0.005;
  bool pace_negatives = true;                  // negatives paced by the batch's positives
  std::uint32_t pace_slack = 20;
  double svm_c = 8.0, svm_gamma = 0.02;
  bool grid_search = false;
  std::uint32_t queue_capacity = 8192;
  std::uint32_t save_every_samples = 600;
  bool idle_priority = true;
  double test_training_hold_s = 0.0;  // test hook: every training first waits this long
};

// Odometry datagrams from the robot base (README "Odometry input").
struct OdometryConfig {
  bool enabled = false;                        // false: no odometry, track in the robot frame
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 2370;                   // 0 = an ephemeral port (tests; see --ready-file)
  std::uint32_t queue_capacity = 512;
  std::string sender;                          // accept only this sender IPv4 address when set
  double max_future_s = 1.0;                   // stamps this far after the receive time: refused
  double max_past_s = 10.0;                    // stamps this far before it: refused
};

// The Hokuyo UTM-30LX over SCIP 2.0 (README "Hokuyo"). The mount is the sensor's pose on the
// robot base (the scan plane is taken as horizontal).
struct HokuyoConfig {
  bool enabled = false;
  std::string address = "serial:/dev/ttyACM0";  // serial:DEVICE | tcp:HOST:PORT (UTM-30LX-EW: tcp:192.168.0.10:10940)
  double mount_x_m = 0.0, mount_y_m = 0.0, mount_z_m = 0.3, mount_yaw_deg = 0.0;
  bool intensity = false;                      // ME (distance + intensity) instead of MD
  std::uint32_t first_step = 0, last_step = 1080;
  std::uint32_t cluster = 1;                   // adjacent steps merged by the sensor
  std::uint32_t skip = 0;                      // scans skipped between two sent (0..9)
  double read_timeout_s = 0.5;                 // no scan this long: reconnect (20 scan periods)
  double reconnect_min_s = 0.5, reconnect_max_s = 30.0;  // back-off, doubling
  std::uint32_t queue_capacity = 64;           // scans waiting for leg detection
};

// The 2D leg detector (LegDetectorOptions): a pre-trained classifier, the teacher of 3d+2d.
struct LegsConfig {
  std::string model;                           // empty = the model installed with MOTL
  double connection_threshold_m = 0.06;        // segmentation jump distance
  double pair_separation_m = 1.0;              // legs of one person at most this far apart
  double min_leg_probability = 0.5;            // segments below are not legs
  std::uint32_t queue_capacity = 64;           // leg frames waiting for the tracker
  double noise_m = 0.2;                        // tracker: Cartesian observation noise
  std::uint32_t seq_size = 5;                  // tracker: detections that start a track
  double seq_time_s = 0.2;
};

// The ASUS Xtion PRO LIVE through OpenNI2 (README "RGB-D camera"). The mount is the camera's pose
// on the robot base; pitch > 0 tilts it down.
struct XtionConfig {
  bool enabled = false;
  std::string uri;                             // empty = the first OpenNI2 device; a device URI or an .oni file
  std::uint32_t width = 640, height = 480, fps = 30;  // 640x480@30 or 320x240@60 (or @30)
  double mount_x_m = 0.2, mount_y_m = 0.0, mount_z_m = 1.59;
  double mount_pitch_deg = 0.0, mount_yaw_deg = 0.0;
  double frame_timeout_s = 2.0;                // no frame this long: close, back off, reopen
  double reconnect_min_s = 0.5, reconnect_max_s = 30.0;  // back-off, doubling
  std::uint32_t queue_capacity = 4;            // depth frames waiting for upper-body detection
};

// The RGB-D upper-body detector (UpperBodyDetectorOptions; STRANDS upper_body_detector
// defaults), the teacher of 3d+rgbd and all.
struct UpperBodyConfig {
  std::string template_file;                   // empty = the template installed with MOTL
  double min_height_m = 1.0, max_height_m = 2.1;  // the head's top above the floor
  double max_distance_m = 7.0;                 // distance_range_accepted_detections
  double occupancy_threshold = 500.0;          // freespace_threshold at 640x480
  std::uint32_t min_region_bins = 10;          // region_size_threshold
  double max_score = 0.25;                     // evaluation_NMS_threshold_LM (a distance)
  double nms_overlap = 0.3;                    // evaluation_greedy_NMS_overlap_threshold
  double bins_per_m = 20.0;                    // freespace_scaleX, freespace_scaleZ
  double max_depth_m = 7.0;                    // freespace_max_depth_to_cons
  double roi_width_margin = 0.2;               // inc_width_ratio
  double crop_height_margin = 0.2;             // evaluation_inc_height_ratio
  std::uint32_t crop_padding_px = 20;          // evaluation_inc_cropped_height
  std::uint32_t stride_px = 3;                 // evaluation_stride
  std::uint32_t scales = 1;                    // evaluation_nr_scales
  double scale_step = 1.03;                    // evaluation_scale_stride
  double full_confidence_range_m = 4.0;        // confidence falls with (range / this)² beyond
  std::uint32_t queue_capacity = 16;           // upper-body frames waiting for the tracker
  double noise_m = 0.5;                        // tracker: Cartesian observation noise
  std::uint32_t seq_size = 5;                  // tracker: detections that start a track
  double seq_time_s = 0.2;
};

// Track and detection JSON datagrams (README "Output").
struct OutputConfig {
  std::string address;                         // empty = no output
  std::uint16_t port = 7300;
  bool detections = true;                      // also send each revolution's detections
};

// The topics `motl run|eval|replay --bag`, `motl bag import` and `motl annotate --bag` read (README
// "ROS1 bags"); motld itself reads no bags. Defaults: the paper's launch files' topics.
struct BagConfig {
  std::string vlp16_topic = rosbag_io::kDefaultVlp16Topic;
  std::string points_topic = rosbag_io::kDefaultPointsTopic;
  std::string odometry_topic = rosbag_io::kDefaultOdometryTopic;
  std::string scan_topic = rosbag_io::kDefaultLaserScanTopic;
  std::string depth_topic = rosbag_io::kDefaultDepthTopic;
  std::string camera_info_topic = rosbag_io::kDefaultCameraInfoTopic;
  std::string tf_topic = rosbag_io::kDefaultTfTopic;
  std::string tf_static_topic = rosbag_io::kDefaultTfStaticTopic;
};

struct DaemonConfig {
  Vlp16Config vlp16;
  StatusConfig status;
  LogConfig log;
  DetectionConfig detection;
  TrackerConfig tracker;
  LabelsConfig labels;
  LearnerConfig learner;
  OdometryConfig odometry;
  HokuyoConfig hokuyo;
  LegsConfig legs;
  XtionConfig xtion;
  UpperBodyConfig upper_body;
  OutputConfig output;
  BagConfig bag;
  std::string state_dir = "/var/lib/motl";  // learned models and samples (next issues)
};

// A configuration that cannot be used. what() names the source ("FILE:LINE:COL" or
// "--set KEY=VALUE"), the key path and what is wrong, ready to print as is.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads defaults, then the YAML file (when given), then applies each "KEY.PATH=VALUE" override
// onto the YAML tree, then validates. Throws ConfigError.
DaemonConfig load_config(const std::optional<std::string>& path, const std::vector<std::string>& overrides);

// Same, from YAML text; `source_name` stands in for the file name in messages.
DaemonConfig parse_config(const std::string& yaml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides = {});

// The effective configuration as YAML that parse_config() accepts (for --print-config).
std::string to_yaml(const DaemonConfig& config);

// Every key path, e.g. "vlp16.port", in schema order.
std::vector<std::string> config_keys();

// The keys whose values differ, in schema order.
std::vector<std::string> changed_keys(const DaemonConfig& before, const DaemonConfig& after);

}  // namespace motl::daemon
