#include "cluster_truth.hpp"

#include <algorithm>
#include <limits>
#include <map>

namespace motl::tools {

namespace {

Box3 empty_box() {
  Box3 b;
  b.min_m.setConstant(std::numeric_limits<float>::max());
  b.max_m.setConstant(std::numeric_limits<float>::lowest());
  return b;
}

void grow(Box3& b, const LidarPoint& p) {
  const Eigen::Vector3f v(p.x_m, p.y_m, p.z_m);
  b.min_m = b.min_m.cwiseMin(v);
  b.max_m = b.max_m.cwiseMax(v);
}

double volume(const Box3& b) {
  const Eigen::Vector3f s = (b.max_m - b.min_m).cwiseMax(0.0f);
  return static_cast<double>(s.x()) * s.y() * s.z();
}

// Every return the pipeline can put in a cluster: the height filter's survivors and its low band
// (the feet the separated segmentation gives back; empty for the paper's clustering).
template <typename F>
void for_each_surviving(const FilteredCloud& filtered, F&& f) {
  for (std::size_t k = 0; k < filtered.size(); ++k) f(filtered.index[k], filtered.robot_m[k]);
  for (std::size_t k = 0; k < filtered.low_index.size(); ++k) f(filtered.low_index[k], filtered.low_robot_m[k]);
}

}  // namespace

bool contains(const Box3& b, const LidarPoint& p) {
  return p.x_m >= b.min_m.x() && p.x_m <= b.max_m.x() && p.y_m >= b.min_m.y() && p.y_m <= b.max_m.y() &&
         p.z_m >= b.min_m.z() && p.z_m <= b.max_m.z();
}

Box3 points_box(const Revolution& revolution, const std::vector<std::uint32_t>& indices) {
  Box3 b = empty_box();
  for (const std::uint32_t i : indices) grow(b, revolution.points[i]);
  return b;
}

double iou(const Box3& a, const Box3& b) {
  Box3 inter;
  inter.min_m = a.min_m.cwiseMax(b.min_m);
  inter.max_m = a.max_m.cwiseMin(b.max_m);
  const double i = volume(inter);
  const double u = volume(a) + volume(b) - i;
  return u > 0.0 ? i / u : 0.0;
}

std::vector<VisiblePerson> visible_people(const LabelledRevolution& r) {
  std::map<std::uint32_t, VisiblePerson> people;
  for (std::size_t i = 0; i < r.revolution.points.size(); ++i) {
    if (r.object_class[i] != sim::ObjectClass::kPerson) continue;
    auto [it, inserted] = people.try_emplace(r.object_id[i]);
    if (inserted) {
      it->second.object_id = r.object_id[i];
      it->second.box = empty_box();
    }
    grow(it->second.box, r.revolution.points[i]);
    ++it->second.points;
  }
  std::vector<VisiblePerson> out;
  out.reserve(people.size());
  for (auto& [id, person] : people) out.push_back(person);
  return out;
}

std::vector<VisiblePerson> visible_people(const LabelledRevolution& r, const FilteredCloud& filtered,
                                          const VolumeFilterOptions& volume) {
  std::vector<VisiblePerson> people = visible_people(r);  // ordered by object id
  std::vector<std::vector<Eigen::Vector3f>> robot_points(people.size());  // the volume filter's frame
  for (VisiblePerson& p : people) p.surviving_box = empty_box();
  for_each_surviving(filtered, [&](std::uint32_t i, const Eigen::Vector3f& robot_m) {
    if (r.object_class[i] != sim::ObjectClass::kPerson) return;
    const auto it = std::lower_bound(people.begin(), people.end(), r.object_id[i],
                                     [](const VisiblePerson& p, std::uint32_t id) { return p.object_id < id; });
    grow(it->surviving_box, r.revolution.points[i]);
    ++it->surviving_points;
    robot_points[static_cast<std::size_t>(it - people.begin())].push_back(robot_m);
  });
  for (std::size_t j = 0; j < people.size(); ++j) {
    if (robot_points[j].empty()) continue;
    people[j].surviving_human_sized = is_human_sized(bounding_box(robot_points[j].data(), robot_points[j].size()), volume);
  }
  return people;
}

std::vector<VisiblePerson> boxed_people(const Revolution& r, const FilteredCloud& filtered,
                                        const VolumeFilterOptions& volume,
                                        const std::vector<std::pair<std::uint32_t, Box3>>& boxes) {
  std::vector<VisiblePerson> people;
  std::vector<Eigen::Vector3f> robot_points;
  for (const auto& [id, box] : boxes) {
    VisiblePerson p;
    p.object_id = id;
    p.box = box;
    p.surviving_box = empty_box();
    for (const LidarPoint& q : r.points) p.points += contains(box, q);
    robot_points.clear();
    for_each_surviving(filtered, [&](std::uint32_t i, const Eigen::Vector3f& robot_m) {
      const LidarPoint& q = r.points[i];
      if (!contains(box, q)) return;
      grow(p.surviving_box, q);
      ++p.surviving_points;
      robot_points.push_back(robot_m);
    });
    if (!robot_points.empty())
      p.surviving_human_sized = is_human_sized(bounding_box(robot_points.data(), robot_points.size()), volume);
    people.push_back(p);
  }
  return people;
}

ClusterTruth cluster_truth(const LabelledRevolution& r, const std::vector<std::uint32_t>& indices,
                           const std::vector<VisiblePerson>& people) {
  ClusterTruth t;
  t.box = empty_box();
  std::map<std::uint32_t, std::uint32_t> votes;
  for (const std::uint32_t i : indices) {
    grow(t.box, r.revolution.points[i]);
    ++votes[r.object_id[i]];
  }
  std::uint32_t best_votes = 0;
  for (const auto& [id, n] : votes) {
    if (n > best_votes) {  // ties: the lowest id, map order
      best_votes = n;
      t.majority_object = id;
    }
  }
  if (!indices.empty()) {
    t.majority_fraction = static_cast<double>(best_votes) / static_cast<double>(indices.size());
    for (const std::uint32_t i : indices) {
      if (r.object_id[i] == t.majority_object) {
        t.majority_class = r.object_class[i];
        break;
      }
    }
  }
  for (const VisiblePerson& p : people) {
    const double o = iou(t.box, p.box);
    if (o > t.best_iou) {
      t.best_iou = o;
      t.best_person = p.object_id;
    }
    if (p.surviving_points == 0) continue;
    const double s = iou(t.box, p.surviving_box);
    if (s > t.best_iou_surviving) {
      t.best_iou_surviving = s;
      t.best_person_surviving = p.object_id;
    }
  }
  return t;
}

}  // namespace motl::tools
