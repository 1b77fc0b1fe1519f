#include "leg_evaluation.hpp"

#include <algorithm>
#include <map>
#include <tuple>

#include <Eigen/Core>

namespace motl::tools {
namespace {

double ratio(std::uint64_t a, std::uint64_t b) { return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b); }

}  // namespace

bool hits_leg(const sim::StepHit& hit) {
  return hit.object_class == sim::ObjectClass::kPerson && sim::leg_side(hit.part) != sim::Side::kNone;
}

bool is_leg_segment(const std::vector<sim::StepHit>& hits, const std::uint32_t* indices, std::size_t count) {
  std::size_t legs = 0;
  for (std::size_t i = 0; i < count; ++i) legs += indices[i] < hits.size() && hits_leg(hits[indices[i]]);
  return 2 * legs > count;
}

void BinaryScore::add(bool truth, bool predicted) {
  if (truth) {
    ++(predicted ? tp : fn);
  } else {
    ++(predicted ? fp : tn);
  }
}
double BinaryScore::accuracy() const { return ratio(tp + tn, total()); }
double BinaryScore::precision() const { return ratio(tp, tp + fp); }
double BinaryScore::recall() const { return ratio(tp, tp + fn); }

double PeopleScore::precision() const { return ratio(matched, detections); }
double PeopleScore::recall() const { return ratio(found, in_view); }

void score_people(const DetectionFrame& frame, const std::vector<sim::LegTruth>& legs, const PeopleScoring& scoring,
                  PeopleScore& score) {
  struct Person {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int legs = 0;
    bool in_view = false;
  };
  std::map<std::uint32_t, Person> people;  // ordered: deterministic
  for (const sim::LegTruth& leg : legs) {
    Person& p = people[leg.person];
    p.sum += Eigen::Vector2d(leg.sensor.x_m, leg.sensor.y_m);
    ++p.legs;
    p.in_view = p.in_view || leg.returns >= scoring.min_leg_returns;
  }
  std::vector<Eigen::Vector2d> at;
  std::vector<bool> in_view;
  for (const auto& [id, p] : people) {
    at.push_back(p.sum / static_cast<double>(p.legs));
    in_view.push_back(p.in_view);
    score.in_view += p.in_view ? 1 : 0;
  }
  // Nearest pairs first, one-to-one.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t d = 0; d < frame.detections.size(); ++d) {
    for (std::size_t p = 0; p < at.size(); ++p) {
      const double dist = (frame.detections[d].position_m - at[p]).norm();
      if (dist <= scoring.gate_m) pairs.emplace_back(dist, d, p);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used_detection(frame.detections.size(), false), used_person(at.size(), false);
  for (const auto& [dist, d, p] : pairs) {
    if (used_detection[d] || used_person[p]) continue;
    used_detection[d] = used_person[p] = true;
    ++score.matched;
    score.found += in_view[p] ? 1 : 0;
  }
  score.detections += frame.detections.size();
}

std::size_t LegSamples::legs() const {
  return static_cast<std::size_t>(std::count(is_leg.begin(), is_leg.end(), std::uint8_t{1}));
}

void collect_leg_samples(const LabelledScan& scan, const LegSegmentationOptions& segmentation, LegSamples& out) {
  ScanPoints points;
  to_points(scan.scan, points);
  LegSegments segments;
  segment_scan(scan.scan, points, segmentation, segments);
  for (std::size_t k = 0; k < segments.size(); ++k) {
    out.features.push_back(leg_features(points, segments.data(k), segments.count(k)));
    out.is_leg.push_back(is_leg_segment(scan.hits, segments.data(k), segments.count(k)) ? 1 : 0);
  }
}

}  // namespace motl::tools
