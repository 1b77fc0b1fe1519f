#pragma once
// Ground, ceiling and self removal before clustering (original-implementation notes §2, step 1).
//
// The original cuts z to [-0.8, 1.2] m in the *sensor* frame, i.e. from the floor to 2.0 m above
// it for a sensor mounted 0.8 m high. Here the cut is in the robot frame (base_link on the floor,
// REP-103), so it does not depend on the mounting height: the defaults keep points 0.2–2.0 m above
// the floor (0.2 m rather than 0 so that floor returns with range noise and small slopes are
// removed; people keep their legs above the knee). There is no RANSAC plane and no voxel grid, as
// in the original. Points closer than min_range_m to the sensor (the robot itself, the VLP-16's
// near blind zone; 0.4 m as the original's driver) or beyond max_range_m (40 m, the outer ring)
// and non-finite points are dropped.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "motl/core/lidar_point.hpp"

namespace motl {

struct HeightFilterOptions {
  // Sensor pose on the robot base: p_robot = sensor_to_robot · p_sensor. Default: level, 0.8 m up.
  Eigen::Isometry3f sensor_to_robot = Eigen::Isometry3f(Eigen::Translation3f(0.0f, 0.0f, 0.8f));
  float z_min_m = 0.2f;   // robot frame, inclusive
  float z_max_m = 2.0f;   // robot frame, inclusive
  float min_range_m = 0.4f;   // 3-D distance from the sensor, inclusive
  float max_range_m = 40.0f;  // inclusive
  // Points in (z_max_m, z_max_m + above_band_m] are kept apart (FilteredCloud::above_m): what
  // is over a cluster's footprint (a wall or pillar goes on up, a person does not). 0 = none.
  float above_band_m = 2.0f;
  // Points in [z_min_m - low_band_m, z_min_m) are kept apart (FilteredCloud::low_*): the feet and
  // shins under a cluster, which the separated segmentation gives back to the cluster above them
  // (Detection3dOptions::low_margin_m). 0 = none kept. Floor returns lie below the band.
  float low_band_m = 0.15f;
};

// The points that survive, in revolution order (struct of arrays, reused between revolutions).
struct FilteredCloud {
  std::vector<std::uint32_t> index;       // into Revolution::points
  std::vector<Eigen::Vector3f> sensor_m;  // as received
  std::vector<Eigen::Vector3f> robot_m;   // sensor_to_robot applied
  std::vector<float> range_m;             // distance from the sensor
  std::vector<std::uint8_t> intensity;
  std::vector<Eigen::Vector3f> above_m;  // robot frame, the points just above z_max_m
  // The points just below z_min_m (HeightFilterOptions::low_band_m), in revolution order.
  std::vector<std::uint32_t> low_index;
  std::vector<Eigen::Vector3f> low_robot_m;
  std::vector<float> low_range_m;
  std::vector<std::uint8_t> low_intensity;
  std::size_t size() const { return index.size(); }
  void clear();
};

// Replaces `out` with the points of `revolution` that pass the filter. Allocation-free once
// `out` has grown.
void filter_height(const Revolution& revolution, const HeightFilterOptions& options, FilteredCloud& out);

}  // namespace motl
