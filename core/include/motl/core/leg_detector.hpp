#pragma once
// The 2D-LiDAR leg detector, one of the paper's static detectors (Yan et al. IROS 2018 §III-B:
// the ROS leg_detector, Arras et al. 2007): one LaserScan in, one DetectionFrame of people out.
//
//   1. segmentation (leg_features.hpp, splitConnected + removeLessThan(5))
//   2. the 14 features of every segment (calcLegFeatures)
//   3. P(leg) of every segment: the random forest (leg_classifier.hpp)
//   4. legs: segments with P(leg) >= leg_min_probability, at the mean of their points (the
//      original's SampleSet::center()), moved into the robot frame by the mount
//   5. people: legs paired within leg_pair_separation_m, closest pair first (the original's
//      pairLegs means this but never updates its closest distance, so it takes the last pair
//      under the limit); a person is at the midpoint of its two legs, with probability the
//      product of theirs (the original's people reliability)
//   6. a leg left without a partner is a person on its own (lone_leg_people, on by default)
//      when P(leg) >= lone_leg_min_probability: at the leg, with probability P(leg)², the value
//      of a pair of two such legs, so that a lone leg never ranks above a pair. A person often
//      shows one segment only: one leg hides the other when they walk across the beam, and two
//      legs side by side closer than the connection threshold are one segment. On held-out
//      simulated scans (README "2D leg detector") pairs alone found 61% of the people in view
//      at 99.4% precision, pairs and lone legs 93% at 97%. Off, the detector publishes pairs
//      only, as the original's people_tracker_measurements.
//
// Not here, deliberately: the original's per-leg Kalman tracks and its "reliability" (a scalar
// Kalman filter smoothing P(leg) over scans, 4 / 0.002 / 10), the seeds and the partner memory
// across scans. MOTL's tracker merges every detector's frames and does the tracking; this
// detector is memoryless, so each scan's frame depends on that scan alone.
//
// Frames: the scan plane is taken to be horizontal (the mount has no roll or pitch); a point
// p_s of the sensor frame is at R(yaw)·p_s + (x_m, y_m) in the robot frame (REP-103 base frame
// on the floor). z_m, the plane's height, is kept for the consumers of the mount.
//
// Owned by one thread (the leg detection thread): holds scratch buffers reused per scan. The
// forest is shared, immutable.

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "motl/core/detection.hpp"
#include "motl/core/laser_scan.hpp"
#include "motl/core/leg_classifier.hpp"
#include "motl/core/leg_features.hpp"

namespace motl {

// Where the 2D LiDAR sits on the robot base.
struct LaserMount {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;      // height of the scan plane above the floor
  double yaw_rad = 0.0;  // sensor x axis from the robot's, counter-clockwise
};

struct LegDetectorOptions {
  LegSegmentationOptions segmentation;
  // A segment is a leg when P(leg) >= this (the original's leg_reliability_limit 0.7 applies to
  // the smoothed reliability, which this detector does not keep; see the README for the figures
  // behind this value).
  double leg_min_probability = 0.5;
  double leg_pair_separation_m = 1.0;  // leg_pair_separation
  bool lone_leg_people = true;
  double lone_leg_min_probability = 0.8;
};

// One segment of the last scan, classified.
struct LegSegment {
  Eigen::Vector2d sensor_m = Eigen::Vector2d::Zero();  // mean of the points, sensor frame
  Eigen::Vector2d robot_m = Eigen::Vector2d::Zero();   // the same, robot frame
  double probability = 0.0;                            // P(leg)
  int person = -1;  // index of its person in the frame's detections, -1 when none
};

class LegDetector {
 public:
  // Throws std::invalid_argument when `forest` is null or an option is out of range
  // (connection threshold or separation not positive, probabilities outside [0, 1]).
  LegDetector(std::shared_ptr<const LegForest> forest, LaserMount mount, LegDetectorOptions options = {});

  // The people of one scan, robot frame: detector kLegs2d, stamp = scan.stamp_ns() (also each
  // detection's), one Detection per person (position, probability; no cluster id, features or
  // box), in the order they were paired (closest pair first), then lone legs by segment.
  DetectionFrame detect(const LaserScan& scan);

  // The intermediate results of the last detect(), valid until the next call: the segments,
  // their features and their classification (all indexed alike).
  const LegSegments& segments() const { return segments_; }
  const std::vector<LegFeatureVector>& features() const { return features_; }
  const std::vector<LegSegment>& classified() const { return classified_; }
  const ScanPoints& points() const { return points_; }

  const LaserMount& mount() const { return mount_; }
  const LegDetectorOptions& options() const { return options_; }

 private:
  std::shared_ptr<const LegForest> forest_;
  LaserMount mount_;
  LegDetectorOptions options_;
  ScanPoints points_;
  LegSegments segments_;
  std::vector<LegFeatureVector> features_;
  std::vector<double> probabilities_;
  std::vector<LegSegment> classified_;
  std::vector<std::uint32_t> legs_;        // segments that are legs
  std::vector<Eigen::Vector2d> leg_at_m_;  // their robot-frame positions
};

// Pairs legs into people, closest pair first (step 5 above), for the detector and its tests.
// `position_m` and `probability` describe the legs; returns index pairs (a < b), each leg in at
// most one pair, ordered by distance (ties: by a, then b).
std::vector<std::pair<std::uint32_t, std::uint32_t>> pair_legs(const std::vector<Eigen::Vector2d>& position_m,
                                                               double max_separation_m);

}  // namespace motl
