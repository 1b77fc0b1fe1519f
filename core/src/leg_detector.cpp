#include "motl/core/leg_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

#include <Eigen/Geometry>

namespace motl {
namespace {

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("leg detector: ") + what);
}

bool is_probability(double p) { return p >= 0.0 && p <= 1.0; }

}  // namespace

std::vector<std::pair<std::uint32_t, std::uint32_t>> pair_legs(const std::vector<Eigen::Vector2d>& position_m,
                                                               double max_separation_m) {
  struct Candidate {
    double distance_m;
    std::uint32_t a, b;
  };
  std::vector<Candidate> candidates;
  const auto n = static_cast<std::uint32_t>(position_m.size());
  for (std::uint32_t a = 0; a < n; ++a) {
    for (std::uint32_t b = a + 1; b < n; ++b) {
      const double d = (position_m[a] - position_m[b]).norm();
      if (d <= max_separation_m) candidates.push_back({d, a, b});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.distance_m, x.a, x.b) < std::tie(y.distance_m, y.a, y.b);
  });
  std::vector<std::uint8_t> taken(n, 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const Candidate& c : candidates) {
    if (taken[c.a] != 0 || taken[c.b] != 0) continue;
    taken[c.a] = taken[c.b] = 1;
    pairs.emplace_back(c.a, c.b);
  }
  return pairs;
}

LegDetector::LegDetector(std::shared_ptr<const LegForest> forest, LaserMount mount, LegDetectorOptions options)
    : forest_(std::move(forest)), mount_(mount), options_(options) {
  check(forest_ != nullptr, "no classifier");
  check(options_.segmentation.connection_threshold_m > 0.0, "connection threshold must be positive");
  check(options_.leg_pair_separation_m > 0.0, "leg pair separation must be positive");
  check(is_probability(options_.leg_min_probability), "leg_min_probability outside [0, 1]");
  check(is_probability(options_.lone_leg_min_probability), "lone_leg_min_probability outside [0, 1]");
}

DetectionFrame LegDetector::detect(const LaserScan& scan) {
  DetectionFrame frame;
  frame.detector = DetectorId::kLegs2d;
  frame.stamp_ns = scan.stamp_ns();

  // 1-3: segments, features, P(leg).
  to_points(scan, points_);
  segment_scan(scan, points_, options_.segmentation, segments_);
  const std::size_t count = segments_.size();
  features_.resize(count);
  for (std::size_t k = 0; k < count; ++k) features_[k] = leg_features(points_, segments_.data(k), segments_.count(k));
  probabilities_.resize(count);
  forest_->probabilities(features_.data(), count, probabilities_.data());

  // 4: legs at the mean of their points, robot frame.
  const Eigen::Rotation2Dd yaw(mount_.yaw_rad);
  const Eigen::Vector2d offset(mount_.x_m, mount_.y_m);
  classified_.resize(count);
  legs_.clear();
  leg_at_m_.clear();
  for (std::size_t k = 0; k < count; ++k) {
    LegSegment& s = classified_[k];
    s.sensor_m.setZero();
    const std::uint32_t* idx = segments_.data(k);
    for (std::size_t i = 0; i < segments_.count(k); ++i) s.sensor_m += points_.point_m[idx[i]];
    s.sensor_m /= static_cast<double>(segments_.count(k));
    s.robot_m = yaw * s.sensor_m + offset;
    s.probability = probabilities_[k];
    s.person = -1;
    if (s.probability >= options_.leg_min_probability) {
      legs_.push_back(static_cast<std::uint32_t>(k));
      leg_at_m_.push_back(s.robot_m);
    }
  }

  // 5: pairs, closest first, at their midpoint with the product of the legs' probabilities.
  auto add_person = [&](const Eigen::Vector2d& at_m, double probability) {
    Detection d;
    d.detector = DetectorId::kLegs2d;
    d.stamp_ns = frame.stamp_ns;
    d.position_m = at_m;
    d.probability = probability;
    frame.detections.push_back(d);
    return static_cast<int>(frame.detections.size() - 1);
  };
  for (const auto& [a, b] : pair_legs(leg_at_m_, options_.leg_pair_separation_m)) {
    LegSegment& left = classified_[legs_[a]];
    LegSegment& right = classified_[legs_[b]];
    const int person = add_person(0.5 * (left.robot_m + right.robot_m), left.probability * right.probability);
    left.person = right.person = person;
  }

  // 6: lone legs, when asked for.
  if (options_.lone_leg_people) {
    for (std::uint32_t k : legs_) {
      LegSegment& s = classified_[k];
      if (s.person < 0 && s.probability >= options_.lone_leg_min_probability) {
        s.person = add_person(s.robot_m, s.probability * s.probability);
      }
    }
  }
  return frame;
}

}  // namespace motl
