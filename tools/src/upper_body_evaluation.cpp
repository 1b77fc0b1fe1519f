#include "upper_body_evaluation.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace motl::tools {

namespace {

std::size_t range_band(double distance_m) {
  std::size_t b = 0;
  while (b + 1 < kUpperBodyRangeBands_m.size() && distance_m >= kUpperBodyRangeBands_m[b]) ++b;
  return b;
}

std::size_t posture(sim::Activity a) {
  switch (a) {
    case sim::Activity::kWalking: return 1;
    case sim::Activity::kSitting: return 2;
    default: return 0;
  }
}

double ratio(std::uint64_t a, std::uint64_t b) { return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b); }

}  // namespace

double UpperBodyCounts::precision() const { return ratio(matched, detections); }
double UpperBodyCounts::recall() const { return ratio(found, detectable); }

void score_upper_bodies(const DetectionFrame& frame, const std::vector<sim::UpperBodyTruth>& people,
                        const UpperBodyScoring& scoring, UpperBodyScore& score) {
  // Every (detection, person) pair within the gate, nearest first; each side matched once.
  struct Pair {
    double d2;
    std::size_t detection, person;
  };
  std::vector<Pair> pairs;
  const double gate2 = scoring.gate_m * scoring.gate_m;
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    for (std::size_t j = 0; j < people.size(); ++j) {
      const Eigen::Vector2d head(people[j].head_top_robot.x(), people[j].head_top_robot.y());
      const double d2 = (frame.detections[i].position_m - head).squaredNorm();
      if (d2 <= gate2) pairs.push_back({d2, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.d2 != b.d2 ? a.d2 < b.d2 : a.detection != b.detection ? a.detection < b.detection : a.person < b.person;
  });
  std::vector<int> match_of_person(people.size(), -1);
  std::vector<bool> detection_used(frame.detections.size(), false);
  for (const Pair& p : pairs) {
    if (detection_used[p.detection] || match_of_person[p.person] >= 0) continue;
    detection_used[p.detection] = true;
    match_of_person[p.person] = static_cast<int>(p.detection);
  }
  score.all.detections += frame.detections.size();
  for (std::size_t j = 0; j < people.size(); ++j) {
    const sim::UpperBodyTruth& t = people[j];
    UpperBodyCounts& band = score.by_range[range_band(t.distance_m)];
    UpperBodyCounts& pose = score.by_posture[posture(t.activity)];
    const bool matched = match_of_person[j] >= 0;
    if (matched) ++score.all.matched;
    if (!t.detectable) continue;
    for (UpperBodyCounts* c : {&score.all, &band, &pose}) {
      ++c->detectable;
      if (matched) ++c->found;
    }
  }
}

void collect_template_examples(const LabelledDepthFrame& frame, UpperBodyRoiFinder& finder,
                               std::vector<UpperBodyRoi>& rois, const UpperBodyScoring& scoring,
                               std::vector<TemplateExample>& out) {
  finder.find(frame.image, rois);
  for (const UpperBodyRoi& roi : rois) {
    if (roi.status != UpperBodyRoiStatus::kAccepted) continue;
    int inside = 0;
    bool detectable = false;
    for (const sim::UpperBodyTruth& t : frame.people) {
      const double x = t.head_top_robot.x(), y = t.head_top_robot.y();
      if (x >= roi.box_m.min_m.x() - scoring.gate_m && x <= roi.box_m.max_m.x() + scoring.gate_m &&
          y >= roi.box_m.min_m.y() - scoring.gate_m && y <= roi.box_m.max_m.y() + scoring.gate_m) {
        ++inside;
        detectable = t.detectable;
      }
    }
    if (inside == 1 && detectable) out.push_back(TemplateExample{frame.image, roi.region});
  }
}

std::string upper_body_score_table(const UpperBodyScore& score) {
  std::string md = "| people | detectable | found | recall | detections | precision |\n|---|---:|---:|---:|---:|---:|\n";
  char line[160];
  auto row = [&](const char* name, const UpperBodyCounts& c) {
    std::snprintf(line, sizeof line, "| %s | %llu | %llu | %.3f | – | – |\n", name,
                  static_cast<unsigned long long>(c.detectable), static_cast<unsigned long long>(c.found), c.recall());
    md += line;
  };
  const UpperBodyCounts& a = score.all;
  std::snprintf(line, sizeof line, "| all | %llu | %llu | %.3f | %llu | %.3f |\n",
                static_cast<unsigned long long>(a.detectable), static_cast<unsigned long long>(a.found), a.recall(),
                static_cast<unsigned long long>(a.detections), a.precision());
  md += line;
  const char* bands[] = {"< 1.5 m", "1.5–2.5 m", "2.5–3.5 m", "> 3.5 m"};
  for (std::size_t b = 0; b < score.by_range.size(); ++b) row(bands[b], score.by_range[b]);
  const char* postures[] = {"standing", "walking", "sitting"};
  for (std::size_t p = 0; p < score.by_posture.size(); ++p) row(postures[p], score.by_posture[p]);
  return md;
}

}  // namespace motl::tools
