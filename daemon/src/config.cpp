// YAML -> DaemonConfig. One schema (visit_config) drives loading, printing and the key list, so
// the three cannot disagree.

#include "motl/daemon/config.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>

#include <yaml-cpp/yaml.h>

namespace motl::daemon {
namespace {

// A value check throws std::invalid_argument with what is expected; the loader adds the location.
template <typename T>
using Check = void (*)(const T&);

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}
bool is_ipv6(const std::string& s) {
  in6_addr a{};
  return inet_pton(AF_INET6, s.c_str(), &a) == 1;
}

// The UDP sockets (UdpSource, JsonSender) are IPv4 only; the status server takes both.
void check_ipv4(const std::string& s) {
  if (is_ipv6(s))
    throw std::invalid_argument("expected an IPv4 address such as 0.0.0.0 (the UDP sockets are IPv4 only)");
  if (!is_ipv4(s)) throw std::invalid_argument("expected an IPv4 address such as 0.0.0.0");
}
void check_ip(const std::string& s) {
  if (!is_ipv4(s) && !is_ipv6(s)) throw std::invalid_argument("expected an IPv4 or IPv6 address such as 127.0.0.1");
}
void check_optional_ipv4(const std::string& s) {
  if (!s.empty()) check_ipv4(s);
}
void check_optional_multicast(const std::string& s) {
  if (s.empty()) return;
  in_addr a{};
  if (inet_pton(AF_INET, s.c_str(), &a) != 1 || (ntohl(a.s_addr) >> 28) != 0xE)
    throw std::invalid_argument("expected an IPv4 multicast address (224.0.0.0/4) or empty");
}
void check_rcvbuf(const std::int64_t& v) {
  if (v < 4096 || v > (std::int64_t{1} << 30)) throw std::invalid_argument("expected bytes in [4096, 1073741824]");
}
void check_queue_capacity(const std::uint32_t& v) {
  if (v < 16 || v > (1u << 20)) throw std::invalid_argument("expected packets in [16, 1048576]");
}

// Bounded ranges. Every queue and store is allocated up front from its key, so each has an upper
// bound that fits in memory (200000000 samples would be std::bad_alloc at startup, naming no key).
// core/ takes the metric keys as float or divides by them: their ranges keep them finite and,
// where they must be positive, far from float underflow (1e-300 becomes 0.0f and reaches 0/0 in
// the clusterer's cell size).
void check_in(double v, double low, double high, const char* unit) {
  if (!(v >= low && v <= high)) {
    char text[96];
    std::snprintf(text, sizeof text, "expected %s in [%g, %g]", unit, low, high);
    throw std::invalid_argument(text);
  }
}
void check_count_in(std::uint32_t v, std::uint32_t low, std::uint32_t high, const char* unit) {
  if (v < low || v > high)
    throw std::invalid_argument("expected " + std::string(unit) + " in [" + std::to_string(low) + ", " +
                                std::to_string(high) + "]");
}
void check_offset_m(const double& v) { check_in(v, -10.0, 10.0, "metres"); }
void check_min_range_m(const double& v) { check_in(v, 0.0, 200.0, "metres"); }
void check_max_range_m(const double& v) { check_in(v, 0.1, 200.0, "metres"); }
void check_tolerance_step_m(const double& v) { check_in(v, 0.001, 1.0, "metres"); }
void check_min_size_m(const double& v) { check_in(v, 0.0, 10.0, "metres"); }
void check_max_size_m(const double& v) { check_in(v, 0.01, 10.0, "metres"); }
void check_accel_std(const double& v) { check_in(v, 0.01, 100.0, "m/s^2"); }
void check_std_limit_m(const double& v) { check_in(v, 0.01, 100.0, "metres"); }
void check_noise(const double& v) { check_in(v, 1e-4, 100.0, "a standard deviation (rad or m)"); }
void check_seq_time_s(const double& v) { check_in(v, 0.01, 60.0, "seconds"); }
void check_cluster_points(const std::uint32_t& v) { check_count_in(v, 1, 1000000, "points"); }
void check_seq_size(const std::uint32_t& v) { check_count_in(v, 1, 1000, "detections"); }
void check_revolution_queue(const std::uint32_t& v) { check_count_in(v, 1, 256, "revolutions"); }
void check_frame_queue(const std::uint32_t& v) { check_count_in(v, 1, 1024, "frames"); }
void check_reorder_window(const double& v) {
  if (!(v > 0.0 && v <= 60.0)) throw std::invalid_argument("expected (0, 60] s");
}
void check_sample_queue(const std::uint32_t& v) { check_count_in(v, 1, 65536, "samples"); }
void check_odometry_queue(const std::uint32_t& v) { check_count_in(v, 1, 65536, "messages"); }
void check_sample_count(const std::uint32_t& v) { check_count_in(v, 1, 100000, "samples"); }
void check_validation_count(const std::uint32_t& v) { check_count_in(v, 0, 10000, "samples"); }
void check_azimuth(const double& v) {
  if (!(v >= 0.0 && v < 360.0)) throw std::invalid_argument("expected degrees in [0, 360)");
}
void check_interval(const double& v) {
  if (!(v >= 0.1 && v <= 86400.0)) throw std::invalid_argument("expected seconds in [0.1, 86400]");
}
void check_level(const std::string& s) {
  static const char* const kLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  if (std::find(std::begin(kLevels), std::end(kLevels), s) == std::end(kLevels))
    throw std::invalid_argument("expected one of trace, debug, info, warn, error, critical, off");
}
template <typename T>
void check_positive(const T& v) {
  if (!(v > T{0})) throw std::invalid_argument("expected a positive value");
}
void check_non_negative(const double& v) {
  if (!(v >= 0.0)) throw std::invalid_argument("expected a value >= 0");
}
void check_cluster_metres(const double& v) {
  if (!(v >= 0.0 && v <= 1.0)) throw std::invalid_argument("expected metres in [0, 1]");
}
void check_hold_seconds(const double& v) {
  if (!(v >= 0.0 && v <= 3600.0)) throw std::invalid_argument("expected seconds in [0, 3600]");
}
void check_stamp_window(const double& v) {
  if (!(v >= 0.001 && v <= 3600.0)) throw std::invalid_argument("expected seconds in [0.001, 3600]");
}
void check_status_connections(const std::uint32_t& v) {
  if (v < 1 || v > 512) throw std::invalid_argument("expected connections in [1, 512]");
}
void check_status_viewers(const std::uint32_t& v) {
  if (v > 256) throw std::invalid_argument("expected viewers in [0, 256] (0: no live view)");
}
void check_view_points(const std::uint32_t& v) {
  if (v < 100 || v > 30000) throw std::invalid_argument("expected points in [100, 30000]");
}
void check_client_timeout(const double& v) {
  if (!(v >= 0.05 && v <= 60.0)) throw std::invalid_argument("expected seconds in [0.05, 60]");
}
void check_probability(const double& v) {
  if (!(v > 0.0 && v < 1.0)) throw std::invalid_argument("expected a probability in (0, 1)");
}
void check_fraction(const double& v) {
  if (!(v >= 0.0 && v <= 1.0)) throw std::invalid_argument("expected a fraction in [0, 1]");
}
void check_angle(const double& v) {
  if (!(v >= -360.0 && v <= 360.0)) throw std::invalid_argument("expected degrees in [-360, 360]");
}
template <const char* const* kChoices, std::size_t kCount>
void check_choice(const std::string& s) {
  if (std::find(kChoices, kChoices + kCount, s) == kChoices + kCount) {
    std::string list;
    for (std::size_t i = 0; i < kCount; ++i) list += (i ? ", " : "") + std::string(kChoices[i]);
    throw std::invalid_argument("expected one of " + list);
  }
}
constexpr const char* kFilters[] = {"ukf", "ekf"};
constexpr const char* kAssociations[] = {"optimal", "greedy"};
constexpr const char* kObservationModels[] = {"polar", "cartesian"};
constexpr const char* kLabelModes[] = {"3d-only", "3d+2d", "3d+rgbd", "all"};
constexpr const char* kSegmentations[] = {"separated", "adaptive"};
void check_segmentation(const std::string& s) { check_choice<kSegmentations, 2>(s); }
void check_split_cell_m(const double& v) { check_in(v, 0.02, 0.5, "metres"); }
void check_head_height_m(const double& v) { check_in(v, 0.3, 3.0, "metres"); }
void check_split_radius_m(const double& v) { check_in(v, 0.05, 3.0, "metres"); }
void check_head_drop_m(const double& v) { check_in(v, 0.0, 1.0, "metres"); }
void check_static_cell_m(const double& v) { check_in(v, 0.05, 1.0, "metres"); }
void check_static_size_m(const double& v) { check_in(v, 10.0, 200.0, "metres"); }
void check_static_seconds(const double& v) { check_in(v, 0.5, 7200.0, "seconds"); }
void check_static_decay(const double& v) { check_in(v, 0.0, 100.0, "seconds per second"); }
void check_static_margin_m(const double& v) { check_in(v, 0.0, 2.0, "metres"); }
void check_low_m(const double& v) { check_in(v, 0.0, 1.0, "metres"); }
void check_static_fall(const double& v) { check_in(v, 0.0, 10.0, "m/s"); }
void check_filter(const std::string& s) { check_choice<kFilters, 2>(s); }
void check_association(const std::string& s) { check_choice<kAssociations, 2>(s); }
void check_observation_model(const std::string& s) { check_choice<kObservationModels, 2>(s); }
void check_label_mode(const std::string& s) { check_choice<kLabelModes, 4>(s); }
void check_optional_ipv4_output(const std::string& s) {
  if (!s.empty()) check_ipv4(s);
}

// serial:DEVICE or tcp:HOST:PORT (the spelling of `motl sim --hokuyo`).
void check_hokuyo_address(const std::string& s) {
  if (s.rfind("serial:", 0) == 0) {
    if (s.size() == 7) throw std::invalid_argument("expected serial:DEVICE, e.g. serial:/dev/ttyACM0");
    return;
  }
  if (s.rfind("tcp:", 0) == 0) {
    const std::size_t colon = s.rfind(':');
    if (colon <= 4 || colon + 1 >= s.size()) throw std::invalid_argument("expected tcp:HOST:PORT, e.g. tcp:192.168.0.10:10940");
    const std::string port = s.substr(colon + 1);
    if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoul(port) == 0 ||
        std::stoul(port) > 65535)
      throw std::invalid_argument("the port of tcp:HOST:PORT must be within 1..65535");
    return;
  }
  throw std::invalid_argument("expected serial:DEVICE or tcp:HOST:PORT");
}
void check_hokuyo_step(const std::uint32_t& v) { check_count_in(v, 0, 1080, "a step (the UTM-30LX's AMIN..AMAX)"); }
void check_hokuyo_cluster(const std::uint32_t& v) { check_count_in(v, 1, 99, "steps"); }
void check_hokuyo_skip(const std::uint32_t& v) { check_count_in(v, 0, 9, "scans"); }
void check_hokuyo_timeout(const double& v) { check_in(v, 0.05, 60.0, "seconds"); }
void check_hokuyo_backoff(const double& v) { check_in(v, 0.05, 3600.0, "seconds"); }
void check_xtion_width(const std::uint32_t& v) {
  if (v != 640 && v != 320) throw std::invalid_argument("expected 640 or 320 (the Xtion's VGA and QVGA depth modes)");
}
void check_xtion_height(const std::uint32_t& v) {
  if (v != 480 && v != 240) throw std::invalid_argument("expected 480 or 240 (the Xtion's VGA and QVGA depth modes)");
}
void check_xtion_fps(const std::uint32_t& v) {
  if (v != 30 && v != 60) throw std::invalid_argument("expected 30 or 60 frames per second");
}
void check_camera_pitch(const double& v) { check_in(v, -60.0, 60.0, "degrees"); }
void check_head_height(const double& v) { check_in(v, 0.3, 3.0, "metres"); }
void check_ubd_distance(const double& v) { check_in(v, 1.0, 10.0, "metres"); }
void check_occupancy_threshold(const double& v) { check_in(v, 1.0, 1e6, "weighted points"); }
void check_region_bins(const std::uint32_t& v) { check_count_in(v, 1, 10000, "bins"); }
void check_template_score(const double& v) { check_in(v, 0.01, 2.0, "a mean squared distance"); }
void check_bins_per_m(const double& v) { check_in(v, 2.0, 100.0, "bins per metre"); }
void check_ratio_0_2(const double& v) { check_in(v, 0.0, 2.0, "a ratio"); }
void check_padding_px(const std::uint32_t& v) { check_count_in(v, 0, 200, "pixels"); }
void check_stride_px(const std::uint32_t& v) { check_count_in(v, 1, 30, "pixels"); }
void check_scales(const std::uint32_t& v) { check_count_in(v, 1, 20, "scales"); }
void check_scale_step(const double& v) { check_in(v, 1.0, 2.0, "a magnification"); }
void check_scan_queue(const std::uint32_t& v) { check_count_in(v, 2, 4096, "entries"); }
void check_connection_threshold(const double& v) {
  if (!(v > 0.0 && v <= 0.5)) throw std::invalid_argument("expected (0, 0.5] m");
}
void check_pair_separation(const double& v) {
  if (!(v > 0.0 && v <= 3.0)) throw std::invalid_argument("expected (0, 3] m");
}

constexpr const char* kEvidenceRules[] = {"mean", "sum"};
void check_evidence(const std::string& s) { check_choice<kEvidenceRules, 2>(s); }
void check_sample_interval(const double& v) { check_in(v, 0.0, 600.0, "seconds"); }
void check_sample_count_or_zero(const std::uint32_t& v) { check_count_in(v, 0, 100000, "a count"); }

void check_non_empty(const std::string& s) {
  if (s.empty()) throw std::invalid_argument("expected a non-empty path");
}
void check_topic(const std::string& s) {
  if (s.empty() || s.front() != '/' || s.find_first_of(" \t\n") != std::string::npos)
    throw std::invalid_argument("expected a ROS topic name such as /velodyne_packets");
}

// The schema. Visitors provide section(key, body) and field(key, value, check).
template <typename V>
void visit_config(V& v, DaemonConfig& c) {
  v.section("vlp16", [&] {
    v.field("bind_address", c.vlp16.bind_address, &check_ipv4);
    v.field("port", c.vlp16.port);
    v.field("position_port", c.vlp16.position_port);
    v.field("multicast_group", c.vlp16.multicast_group, &check_optional_multicast);
    v.field("sender", c.vlp16.sender, &check_optional_ipv4);
    v.field("rcvbuf_bytes", c.vlp16.rcvbuf_bytes, &check_rcvbuf);
    v.field("queue_capacity", c.vlp16.queue_capacity, &check_queue_capacity);
    v.field("cut_azimuth_deg", c.vlp16.cut_azimuth_deg, &check_azimuth);
  });
  v.section("status", [&] {
    v.field("bind_address", c.status.bind_address, &check_ip);
    v.field("port", c.status.port);
    v.field("log_interval_s", c.status.log_interval_s, &check_interval);
    v.field("max_connections", c.status.max_connections, &check_status_connections);
    v.field("client_timeout_s", c.status.client_timeout_s, &check_client_timeout);
    v.field("max_viewers", c.status.max_viewers, &check_status_viewers);
    v.field("view_points", c.status.view_points, &check_view_points);
  });
  v.section("log", [&] { v.field("level", c.log.level, &check_level); });
  v.section("detection", [&] {
    auto& d = c.detection;
    v.field("sensor_x_m", d.sensor_x_m, &check_offset_m);
    v.field("sensor_y_m", d.sensor_y_m, &check_offset_m);
    v.field("sensor_z_m", d.sensor_z_m, &check_offset_m);
    v.field("sensor_roll_deg", d.sensor_roll_deg, &check_angle);
    v.field("sensor_pitch_deg", d.sensor_pitch_deg, &check_angle);
    v.field("sensor_yaw_deg", d.sensor_yaw_deg, &check_angle);
    v.field("z_min_m", d.z_min_m, &check_offset_m);
    v.field("z_max_m", d.z_max_m, &check_offset_m);
    v.field("above_band_m", d.above_band_m, &check_static_margin_m);
    v.field("min_range_m", d.min_range_m, &check_min_range_m);
    v.field("max_range_m", d.max_range_m, &check_max_range_m);
    v.field("tolerance_step_m", d.tolerance_step_m, &check_tolerance_step_m);
    v.field("min_cluster_points", d.min_cluster_points, &check_cluster_points);
    v.field("max_cluster_points", d.max_cluster_points, &check_cluster_points);
    v.field("merge_ring_splits", d.merge_ring_splits);
    v.field("segmentation", d.segmentation, &check_segmentation);
    v.field("separated_tolerance_step_m", d.separated_tolerance_step_m, &check_tolerance_step_m);
    v.field("separated_merge_ring_splits", d.separated_merge_ring_splits);
    v.field("split_cell_m", d.split_cell_m, &check_split_cell_m);
    v.field("split_min_head_height_m", d.split_min_head_height_m, &check_head_height_m);
    v.field("split_max_head_width_m", d.split_max_head_width_m, &check_split_radius_m);
    v.field("split_separation_m", d.split_separation_m, &check_split_radius_m);
    v.field("split_head_drop_m", d.split_head_drop_m, &check_head_drop_m);
    v.field("split_max_radius_m", d.split_max_radius_m, &check_split_radius_m);
    v.field("static_map", d.static_map);
    v.field("static_cell_m", d.static_cell_m, &check_static_cell_m);
    v.field("static_size_m", d.static_size_m, &check_static_size_m);
    v.field("static_after_s", d.static_after_s, &check_static_seconds);
    v.field("static_max_evidence_s", d.static_max_evidence_s, &check_static_seconds);
    v.field("static_decay_per_s", d.static_decay_per_s, &check_static_decay);
    v.field("static_height_margin_m", d.static_height_margin_m, &check_static_margin_m);
    v.field("static_top_fall_mps", d.static_top_fall_mps, &check_static_fall);
    v.field("low_band_m", d.low_band_m, &check_low_m);
    v.field("low_margin_m", d.low_margin_m, &check_low_m);
    v.field("low_reach_m", d.low_reach_m, &check_low_m);
    v.field("min_width_m", d.min_width_m, &check_min_size_m);
    v.field("max_width_m", d.max_width_m, &check_max_size_m);
    v.field("min_depth_m", d.min_depth_m, &check_min_size_m);
    v.field("max_depth_m", d.max_depth_m, &check_max_size_m);
    v.field("min_height_m", d.min_height_m, &check_min_size_m);
    v.field("max_height_m", d.max_height_m, &check_max_size_m);
    v.field("separated_min_thin_side_m", d.separated_min_thin_side_m, &check_min_size_m);
    v.field("separated_thin_max_across_m", d.separated_thin_max_across_m, &check_max_size_m);
    v.field("negatives_per_revolution", d.negatives_per_revolution);
    v.field("min_negative_points", d.min_negative_points);
    v.field("structure_negatives_per_revolution", d.structure_negatives_per_revolution);
    v.field("queue_capacity", d.queue_capacity, &check_revolution_queue);
  });
  v.section("tracker", [&] {
    auto& t = c.tracker;
    v.field("filter", t.filter, &check_filter);
    v.field("association", t.association, &check_association);
    v.field("accel_std_mps2", t.accel_std_mps2, &check_accel_std);
    v.field("std_limit_m", t.std_limit_m, &check_std_limit_m);
    v.field("lidar3d_model", t.lidar3d_model, &check_observation_model);
    v.field("lidar3d_noise_x", t.lidar3d_noise_x, &check_noise);
    v.field("lidar3d_noise_y", t.lidar3d_noise_y, &check_noise);
    v.field("lidar3d_seq_size", t.lidar3d_seq_size, &check_seq_size);
    v.field("lidar3d_seq_time_s", t.lidar3d_seq_time_s, &check_seq_time_s);
    v.field("queue_capacity", t.queue_capacity, &check_frame_queue);
    v.field("reorder_window_s", t.reorder_window_s, &check_reorder_window);
    v.field("idle_after_s", t.idle_after_s, &check_reorder_window);
  });
  v.section("labels", [&] {
    auto& l = c.labels;
    v.field("mode", l.mode, &check_label_mode);
    v.field("sigma_t", l.sigma_t, &check_probability);
    v.field("probability_clamp", l.probability_clamp, &check_probability);
    v.field("motion_veto_probability", l.motion_veto_probability, &check_fraction);
    v.field("human_min_path_m", l.human_min_path_m, &check_non_negative);
    v.field("human_min_speed_mps", l.human_min_speed_mps, &check_non_negative);
    v.field("human_max_speed_mps", l.human_max_speed_mps, &check_positive<double>);
    v.field("human_min_in_range_fraction", l.human_min_in_range_fraction, &check_fraction);
    v.field("human_min_extent_m", l.human_min_extent_m, &check_non_negative);
    v.field("human_min_height_m", l.human_min_height_m, &check_non_negative);
    v.field("human_max_short_share", l.human_max_short_share, &check_fraction);
    v.field("human_max_structure_share", l.human_max_structure_share, &check_fraction);
    v.field("human_structure_as_negatives", l.human_structure_as_negatives);
    v.field("human_positives_reach_height", l.human_positives_reach_height);
    v.field("human_positives_without_structure", l.human_positives_without_structure);
    v.field("human_positives_min_side_m", l.human_positives_min_side_m, &check_cluster_metres);
    v.field("human_positives_off_static_map", l.human_positives_off_static_map);
    v.field("human_positives_min_thickness_m", l.human_positives_min_thickness_m, &check_cluster_metres);
    v.field("human_positives_below_top_beam", l.human_positives_below_top_beam);
    v.field("min_static_detections", l.min_static_detections, &check_sample_count_or_zero);
    v.field("min_static_share", l.min_static_share, &check_fraction);
    v.field("evidence", l.evidence, &check_evidence);
    v.field("require_motion", l.require_motion);
    v.field("static_negatives", l.static_negatives);
    v.field("static_max_extent_m", l.static_max_extent_m, &check_positive<double>);
    v.field("static_max_speed_mps", l.static_max_speed_mps, &check_positive<double>);
    v.field("static_min_duration_s", l.static_min_duration_s, &check_non_negative);
    v.field("static_max_probability", l.static_max_probability, &check_fraction);
    v.field("sample_interval_s", l.sample_interval_s, &check_sample_interval);
    v.field("max_samples_per_trajectory", l.max_samples_per_trajectory, &check_sample_count_or_zero);
  });
  v.section("learner", [&] {
    auto& l = c.learner;
    v.field("batch_positives", l.batch_positives, &check_sample_count);
    v.field("batch_negatives", l.batch_negatives, &check_sample_count);
    v.field("max_iterations", l.max_iterations, &check_positive<std::uint32_t>);
    v.field("max_samples", l.max_samples, &check_sample_count);
    v.field("validation_per_class", l.validation_per_class, &check_validation_count);
    v.field("halt_on_stability", l.halt_on_stability);
    v.field("stability_min_growth", l.stability_min_growth, &check_non_negative);
    v.field("pace_negatives", l.pace_negatives);
    v.field("pace_slack", l.pace_slack, &check_sample_count_or_zero);
    v.field("svm_c", l.svm_c, &check_positive<double>);
    v.field("svm_gamma", l.svm_gamma, &check_positive<double>);
    v.field("grid_search", l.grid_search);
    v.field("queue_capacity", l.queue_capacity, &check_sample_queue);
    v.field("save_every_samples", l.save_every_samples, &check_positive<std::uint32_t>);
    v.field("idle_priority", l.idle_priority);
    v.field("test_training_hold_s", l.test_training_hold_s, &check_hold_seconds);
  });
  v.section("odometry", [&] {
    v.field("enabled", c.odometry.enabled);
    v.field("bind_address", c.odometry.bind_address, &check_ipv4);
    v.field("port", c.odometry.port);
    v.field("queue_capacity", c.odometry.queue_capacity, &check_odometry_queue);
    v.field("sender", c.odometry.sender, &check_optional_ipv4);
    v.field("max_future_s", c.odometry.max_future_s, &check_stamp_window);
    v.field("max_past_s", c.odometry.max_past_s, &check_stamp_window);
  });
  v.section("hokuyo", [&] {
    auto& h = c.hokuyo;
    v.field("enabled", h.enabled);
    v.field("address", h.address, &check_hokuyo_address);
    v.field("mount_x_m", h.mount_x_m, &check_offset_m);
    v.field("mount_y_m", h.mount_y_m, &check_offset_m);
    v.field("mount_z_m", h.mount_z_m, &check_offset_m);
    v.field("mount_yaw_deg", h.mount_yaw_deg, &check_angle);
    v.field("intensity", h.intensity);
    v.field("first_step", h.first_step, &check_hokuyo_step);
    v.field("last_step", h.last_step, &check_hokuyo_step);
    v.field("cluster", h.cluster, &check_hokuyo_cluster);
    v.field("skip", h.skip, &check_hokuyo_skip);
    v.field("read_timeout_s", h.read_timeout_s, &check_hokuyo_timeout);
    v.field("reconnect_min_s", h.reconnect_min_s, &check_hokuyo_timeout);
    v.field("reconnect_max_s", h.reconnect_max_s, &check_hokuyo_backoff);
    v.field("queue_capacity", h.queue_capacity, &check_scan_queue);
  });
  v.section("legs", [&] {
    auto& l = c.legs;
    v.field("model", l.model);
    v.field("connection_threshold_m", l.connection_threshold_m, &check_connection_threshold);
    v.field("pair_separation_m", l.pair_separation_m, &check_pair_separation);
    v.field("min_leg_probability", l.min_leg_probability, &check_fraction);
    v.field("queue_capacity", l.queue_capacity, &check_scan_queue);
    v.field("noise_m", l.noise_m, &check_noise);
    v.field("seq_size", l.seq_size, &check_seq_size);
    v.field("seq_time_s", l.seq_time_s, &check_seq_time_s);
  });
  v.section("xtion", [&] {
    auto& x = c.xtion;
    v.field("enabled", x.enabled);
    v.field("uri", x.uri);
    v.field("width", x.width, &check_xtion_width);
    v.field("height", x.height, &check_xtion_height);
    v.field("fps", x.fps, &check_xtion_fps);
    v.field("mount_x_m", x.mount_x_m, &check_offset_m);
    v.field("mount_y_m", x.mount_y_m, &check_offset_m);
    v.field("mount_z_m", x.mount_z_m, &check_offset_m);
    v.field("mount_pitch_deg", x.mount_pitch_deg, &check_camera_pitch);
    v.field("mount_yaw_deg", x.mount_yaw_deg, &check_angle);
    v.field("frame_timeout_s", x.frame_timeout_s, &check_hokuyo_timeout);
    v.field("reconnect_min_s", x.reconnect_min_s, &check_hokuyo_timeout);
    v.field("reconnect_max_s", x.reconnect_max_s, &check_hokuyo_backoff);
    v.field("queue_capacity", x.queue_capacity, &check_scan_queue);
  });
  v.section("upper_body", [&] {
    auto& u = c.upper_body;
    v.field("template_file", u.template_file);
    v.field("min_height_m", u.min_height_m, &check_head_height);
    v.field("max_height_m", u.max_height_m, &check_head_height);
    v.field("max_distance_m", u.max_distance_m, &check_ubd_distance);
    v.field("occupancy_threshold", u.occupancy_threshold, &check_occupancy_threshold);
    v.field("min_region_bins", u.min_region_bins, &check_region_bins);
    v.field("max_score", u.max_score, &check_template_score);
    v.field("nms_overlap", u.nms_overlap, &check_fraction);
    v.field("bins_per_m", u.bins_per_m, &check_bins_per_m);
    v.field("max_depth_m", u.max_depth_m, &check_ubd_distance);
    v.field("roi_width_margin", u.roi_width_margin, &check_ratio_0_2);
    v.field("crop_height_margin", u.crop_height_margin, &check_ratio_0_2);
    v.field("crop_padding_px", u.crop_padding_px, &check_padding_px);
    v.field("stride_px", u.stride_px, &check_stride_px);
    v.field("scales", u.scales, &check_scales);
    v.field("scale_step", u.scale_step, &check_scale_step);
    v.field("full_confidence_range_m", u.full_confidence_range_m, &check_ubd_distance);
    v.field("queue_capacity", u.queue_capacity, &check_scan_queue);
    v.field("noise_m", u.noise_m, &check_noise);
    v.field("seq_size", u.seq_size, &check_seq_size);
    v.field("seq_time_s", u.seq_time_s, &check_seq_time_s);
  });
  v.section("output", [&] {
    v.field("address", c.output.address, &check_optional_ipv4_output);
    v.field("port", c.output.port);
    v.field("detections", c.output.detections);
  });
  v.section("bag", [&] {
    v.field("vlp16_topic", c.bag.vlp16_topic, &check_topic);
    v.field("points_topic", c.bag.points_topic, &check_topic);
    v.field("odometry_topic", c.bag.odometry_topic, &check_topic);
    v.field("scan_topic", c.bag.scan_topic, &check_topic);
    v.field("depth_topic", c.bag.depth_topic, &check_topic);
    v.field("camera_info_topic", c.bag.camera_info_topic, &check_topic);
    v.field("tf_topic", c.bag.tf_topic, &check_topic);
    v.field("tf_static_topic", c.bag.tf_static_topic, &check_topic);
  });
  v.field("state_dir", c.state_dir, &check_non_empty);
}

template <typename T>
std::string describe_type() {
  if constexpr (std::is_same_v<T, std::string>) {
    return "a string";
  } else if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "a number";
  } else {
    std::ostringstream s;
    s << "an integer in [" << +std::numeric_limits<T>::min() << ", " << +std::numeric_limits<T>::max() << "]";
    return s.str();
  }
}

// Parses a scalar into T; false when it is not exactly a T.
template <typename T>
bool parse_scalar(const std::string& text, T& out) {
  if constexpr (std::is_same_v<T, std::string>) {
    out = text;
    return true;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (text == "true") {
      out = true;
    } else if (text == "false") {
      out = false;
    } else {
      return false;
    }
    return true;
  } else if constexpr (std::is_floating_point_v<T>) {
    if (text.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v)) return false;
    out = static_cast<T>(v);
    return true;
  } else {
    const char* first = text.data();
    const char* last = first + text.size();
    if (first != last && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, out);
    return ec == std::errc() && ptr == last && first != last;
  }
}

class Loader {
 public:
  Loader(std::string source, std::map<std::string, std::string> from_set)
      : source_(std::move(source)), from_set_(std::move(from_set)) {}

  void run(const YAML::Node& root, DaemonConfig& config) {
    if (root && !root.IsNull() && !root.IsMap()) fail("", root, "the top level must be a mapping of keys");
    stack_.push_back(Frame{root, "", {}});
    visit_config(*this, config);
    check_unknown_keys();
    stack_.pop_back();
  }

  template <typename Body>
  void section(const char* key, Body&& body) {
    Frame& parent = stack_.back();
    parent.known.emplace_back(key);
    const std::string path = join(parent.path, key);
    YAML::Node node = child(parent.node, key);
    if (node && !node.IsNull() && !node.IsMap()) fail(path, node, "expected a mapping of keys");
    stack_.push_back(Frame{node, path, {}});
    body();
    check_unknown_keys();
    stack_.pop_back();
  }

  template <typename T>
  void field(const char* key, T& value, Check<T> check = nullptr) {
    Frame& parent = stack_.back();
    parent.known.emplace_back(key);
    const std::string path = join(parent.path, key);
    const YAML::Node node = child(parent.node, key);
    if (!node) return;  // absent: the default stands
    if (node.IsNull() && std::is_same_v<T, std::string>) {
      value = T{};
    } else if (!node.IsScalar() || !parse_scalar(node.Scalar(), value)) {
      fail(path, node, "expected " + describe_type<T>() + ", got " + show(node));
    }
    if (check != nullptr) {
      try {
        check(value);
      } catch (const std::invalid_argument& e) {
        fail(path, node, std::string(e.what()) + ", got " + show(node));
      }
    }
    locations_[path] = where(path, node);
  }

  std::string location(const std::string& path) const {
    const auto it = locations_.find(path);
    return it == locations_.end() ? source_ : it->second;
  }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::vector<std::string> known;
  };

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }
  static YAML::Node child(const YAML::Node& map, const char* key) {
    if (!map || !map.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& const_map = map;  // const access never inserts
    return const_map[key];
  }
  static std::string show(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a sequence";
    if (node.IsMap()) return "a mapping";
    return "nothing";
  }

  std::string where(const std::string& path, const YAML::Node& node) const {
    const auto it = from_set_.find(path);
    if (it != from_set_.end()) return "--set " + it->second;
    const YAML::Mark mark = node.Mark();
    if (mark.is_null()) return source_;
    return source_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }

  [[noreturn]] void fail(const std::string& path, const YAML::Node& node, const std::string& what) const {
    throw ConfigError(where(path, node) + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  void check_unknown_keys() const {
    const Frame& frame = stack_.back();
    if (!frame.node || !frame.node.IsMap()) return;
    std::set<std::string> seen;
    for (const auto& entry : frame.node) {
      const YAML::Node& key_node = entry.first;
      if (!key_node.IsScalar()) fail(frame.path, key_node, "keys must be plain words");
      const std::string key = key_node.Scalar();
      const std::string path = join(frame.path, key);
      if (!seen.insert(key).second) fail(path, key_node, "duplicate key '" + path + "'");
      if (std::find(frame.known.begin(), frame.known.end(), key) == frame.known.end()) {
        std::string valid;
        for (const std::string& k : frame.known) valid += (valid.empty() ? "" : ", ") + k;
        throw ConfigError(where(path, key_node) + ": unknown key '" + path + "' (valid keys" +
                          (frame.path.empty() ? "" : " in '" + frame.path + "'") + ": " + valid + ")");
      }
    }
  }

  std::string source_;
  std::map<std::string, std::string> from_set_;  // key path -> the override that created it
  std::vector<Frame> stack_;
  std::map<std::string, std::string> locations_;
};

class Emitter {
 public:
  explicit Emitter(YAML::Emitter& out) : out_(out) {}
  template <typename Body>
  void section(const char* key, Body&& body) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    body();
    out_ << YAML::EndMap;
  }
  template <typename T>
  void field(const char* key, T& value, Check<T> = nullptr) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (std::is_same_v<T, std::string>) {
      out_ << YAML::DoubleQuoted << value;
    } else {
      out_ << value;
    }
  }

 private:
  YAML::Emitter& out_;
};


// Every key with its value, "a.b.c=value", as to_yaml prints the value.
class ValueLister {
 public:
  template <typename Body>
  void section(const char* key, Body&& body) {
    prefix_.push_back(std::string(key) + ".");
    body();
    prefix_.pop_back();
  }
  template <typename T>
  void field(const char* key, T& value, Check<T> = nullptr) {
    std::string path;
    for (const std::string& p : prefix_) path += p;
    YAML::Emitter out;
    out.SetDoublePrecision(15);
    out << value;
    values.emplace_back(path + key, out.c_str());
  }
  std::vector<std::pair<std::string, std::string>> values;

 private:
  std::vector<std::string> prefix_;
};

// Puts "a.b.c=value" onto the tree, creating mappings on the way. Records which paths the
// override created, so errors about them say they came from --set.
void apply_override(YAML::Node& root, const std::string& text, std::map<std::string, std::string>& from_set) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + text + ": expected KEY=VALUE, e.g. --set vlp16.port=2368");
  const std::string path = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  YAML::Node value;
  try {
    // An IPv6 address is taken as written: YAML reads "::" as a mapping { ":": null }, and an
    // address should not need YAML quotes inside shell quotes.
    value = is_ipv6(value_text) ? YAML::Node(value_text) : YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + text + ": value is not valid YAML: " + e.msg);
  }
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (parts.back().empty()) throw ConfigError("--set " + text + ": empty component in key '" + path + "'");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node node = root;
  std::string prefix;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    prefix += (i == 0 ? "" : ".") + parts[i];
    if (!node.IsMap()) throw ConfigError("--set " + text + ": '" + prefix + "' is not a mapping in the file");
    const YAML::Node& const_node = node;
    const bool exists = static_cast<bool>(const_node[parts[i]]);
    if (!exists) from_set[prefix] = text;
    if (i + 1 == parts.size()) {
      node[parts[i]] = value;
      from_set[prefix] = text;
    } else {
      if (!exists || const_node[parts[i]].IsNull()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      node.reset(node[parts[i]]);
    }
  }
}

}  // namespace

DaemonConfig parse_config(const std::string& yaml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    // YAML reads `bind_address: ::` as a map value that begins with a ':' (--set takes it as is).
    const bool colon = e.msg.find("illegal map value") != std::string::npos;
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg +
                      (colon ? " (a value that begins with ':', such as the address ::, needs quotes: \"::\")" : ""));
  }
  std::map<std::string, std::string> from_set;
  if (!overrides.empty() && root && !root.IsNull() && !root.IsMap())
    throw ConfigError(source_name + ": the top level must be a mapping of keys");
  for (const std::string& text : overrides) apply_override(root, text, from_set);

  DaemonConfig config;
  Loader loader(source_name, std::move(from_set));
  loader.run(root, config);
  if (config.vlp16.port != 0 && config.vlp16.port == config.vlp16.position_port)
    throw ConfigError(loader.location("vlp16.position_port") +
                      ": vlp16.position_port: must differ from vlp16.port (or be 0 to not listen)");
  const auto require_order = [&loader](double low, double high, const char* low_key, const char* high_key) {
    if (!(low < high))
      throw ConfigError(loader.location(high_key) + ": " + high_key + ": must be greater than " + low_key);
  };
  const DetectionConfig& d = config.detection;
  require_order(d.z_min_m, d.z_max_m, "detection.z_min_m", "detection.z_max_m");
  if (d.segmentation == "separated" && d.z_min_m - d.low_band_m < 0.0)
    throw ConfigError(loader.location("detection.low_band_m") +
                      ": detection.low_band_m: reaches below the floor (detection.z_min_m - low_band_m < 0)");
  require_order(d.min_range_m, d.max_range_m, "detection.min_range_m", "detection.max_range_m");
  require_order(d.min_width_m, d.max_width_m, "detection.min_width_m", "detection.max_width_m");
  require_order(d.min_depth_m, d.max_depth_m, "detection.min_depth_m", "detection.max_depth_m");
  require_order(d.min_height_m, d.max_height_m, "detection.min_height_m", "detection.max_height_m");
  require_order(d.min_cluster_points, d.max_cluster_points, "detection.min_cluster_points",
                "detection.max_cluster_points");
  require_order(d.static_after_s, d.static_max_evidence_s, "detection.static_after_s",
                "detection.static_max_evidence_s");
  if (d.static_size_m / d.static_cell_m > 2000.0)  // 2000² cells of 24 bytes: 96 MB
    throw ConfigError(loader.location("detection.static_size_m") +
                      ": detection.static_size_m: more than 2000 cells of detection.static_cell_m per side");
  require_order(config.labels.human_min_speed_mps, config.labels.human_max_speed_mps, "labels.human_min_speed_mps",
                "labels.human_max_speed_mps");
  require_order(config.tracker.reorder_window_s, config.tracker.idle_after_s, "tracker.reorder_window_s",
                "tracker.idle_after_s");
  const HokuyoConfig& h = config.hokuyo;
  if (h.first_step > h.last_step)
    throw ConfigError(loader.location("hokuyo.last_step") + ": hokuyo.last_step: must not be before hokuyo.first_step");
  require_order(h.reconnect_min_s, h.reconnect_max_s + 1e-9, "hokuyo.reconnect_min_s", "hokuyo.reconnect_max_s");
  const XtionConfig& x = config.xtion;
  if ((x.width == 640) != (x.height == 480))
    throw ConfigError(loader.location("xtion.height") + ": xtion.height: 640 goes with 480 and 320 with 240");
  if (x.width == 640 && x.fps == 60)
    throw ConfigError(loader.location("xtion.fps") + ": xtion.fps: 60 frames per second only at 320x240");
  require_order(x.reconnect_min_s, x.reconnect_max_s + 1e-9, "xtion.reconnect_min_s", "xtion.reconnect_max_s");
  require_order(config.upper_body.min_height_m, config.upper_body.max_height_m, "upper_body.min_height_m",
                "upper_body.max_height_m");
  // Each UDP socket owns its port (no SO_REUSEADDR outside multicast): odometry on a VLP-16 port
  // of an overlapping address would stop startup, so refuse it here.
  const OdometryConfig& o = config.odometry;
  const bool overlapping = o.bind_address == config.vlp16.bind_address || o.bind_address == "0.0.0.0" ||
                           config.vlp16.bind_address == "0.0.0.0";
  if (o.enabled && o.port != 0 && overlapping) {
    for (const auto& [port, key] : {std::pair{config.vlp16.port, "vlp16.port"},
                                    std::pair{config.vlp16.position_port, "vlp16.position_port"}}) {
      if (o.port == port)
        throw ConfigError(loader.location("odometry.port") + ": odometry.port: must differ from " + key);
    }
  }
  return config;
}

DaemonConfig load_config(const std::optional<std::string>& path, const std::vector<std::string>& overrides) {
  if (!path) return parse_config("", "defaults", overrides);
  std::ostringstream buffer;
  {
    std::FILE* f = std::fopen(path->c_str(), "rb");
    if (f == nullptr) throw ConfigError(*path + ": cannot read the configuration file: " + std::strerror(errno));
    char chunk[4096];
    std::size_t n = 0;
    while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buffer.write(chunk, static_cast<std::streamsize>(n));
    // A directory opens, then fails to read (EISDIR): without this it read as an empty file.
    const int error = std::ferror(f) ? errno : 0;
    std::fclose(f);
    if (error != 0) throw ConfigError(*path + ": cannot read the configuration file: " + std::strerror(error));
  }
  return parse_config(buffer.str(), *path, overrides);
}

std::string to_yaml(const DaemonConfig& config) {
  DaemonConfig copy = config;
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::BeginMap;
  Emitter emitter(out);
  visit_config(emitter, copy);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::vector<std::string> config_keys() {
  DaemonConfig config;
  ValueLister lister;
  visit_config(lister, config);
  std::vector<std::string> keys;
  for (const auto& [key, value] : lister.values) keys.push_back(key);
  return keys;
}

std::vector<std::string> changed_keys(const DaemonConfig& before, const DaemonConfig& after) {
  DaemonConfig a = before, b = after;
  ValueLister la, lb;
  visit_config(la, a);
  visit_config(lb, b);
  std::vector<std::string> changed;
  for (std::size_t i = 0; i < la.values.size() && i < lb.values.size(); ++i) {
    if (la.values[i].second != lb.values[i].second) changed.push_back(la.values[i].first);
  }
  return changed;
}

}  // namespace motl::daemon
