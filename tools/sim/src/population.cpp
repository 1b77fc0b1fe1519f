// People: the scene's explicit people and groups, trolley pushers, and the crowd generated from
// the seed. Plans are executed once, here, into timelines; seats are reserved so that no two
// people sit on the same seat at the same time.

#include <algorithm>
#include <cmath>

#include "motl/sim/world.hpp"

namespace motl::sim {
namespace {

constexpr double kSeatApproachM = 0.6;  // people walk to this point in front of a seat first
constexpr double kClearanceM = 0.45;    // keep walking paths this far from obstacles

struct Obstacle {
  Xy centre;
  double radius_m;
};

class SeatBook {
 public:
  explicit SeatBook(std::size_t seats) : busy_(seats) {}
  bool is_free(std::size_t seat, double t0, double t1) const {
    for (const Range& r : busy_[seat]) {
      if (t0 < r.hi && r.lo < t1) return false;
    }
    return true;
  }
  void reserve(std::size_t seat, double t0, double t1) { busy_[seat].push_back({t0, t1}); }

 private:
  std::vector<std::vector<Range>> busy_;
};

double distance(Xy a, Xy b) { return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m); }

// Walks to `to`, going round the first obstacle that the straight line would cross (one detour
// point beside it); enough for pillars and furniture islands in an open hall.
void walk_around(Timeline& tl, Xy to, double speed, const std::vector<Obstacle>& obstacles) {
  for (int detours = 0; detours < 4; ++detours) {
    const Xy from = tl.position();
    const double len = distance(from, to);
    if (len < 1e-6) return;
    const double ux = (to.x_m - from.x_m) / len;
    const double uy = (to.y_m - from.y_m) / len;
    const Obstacle* blocking = nullptr;
    double blocking_s = len;
    for (const Obstacle& o : obstacles) {
      const double r = o.radius_m + kClearanceM;
      if (distance(from, o.centre) < r || distance(to, o.centre) < r) continue;
      const double s = (o.centre.x_m - from.x_m) * ux + (o.centre.y_m - from.y_m) * uy;
      if (s <= 0.0 || s >= len) continue;
      const double lateral = -(o.centre.x_m - from.x_m) * uy + (o.centre.y_m - from.y_m) * ux;
      if (std::abs(lateral) < r && s < blocking_s) {
        blocking = &o;
        blocking_s = s;
      }
    }
    if (blocking == nullptr) break;
    // n = (-uy, ux) points to the left of travel; pass on the side opposite the centre.
    const double lateral = -(blocking->centre.x_m - from.x_m) * uy + (blocking->centre.y_m - from.y_m) * ux;
    const double side = lateral > 0.0 ? 1.0 : -1.0;
    const double r = blocking->radius_m + kClearanceM + 0.1;
    tl.walk_to({blocking->centre.x_m + side * uy * r, blocking->centre.y_m - side * ux * r}, speed);
  }
  tl.walk_to(to, speed);
}

}  // namespace

void World::build_people(std::uint64_t seed, double horizon_s) {
  std::vector<Obstacle> obstacles;
  for (const Body& b : statics_) {
    if (b.object_class == ObjectClass::kWall) continue;
    const Vec3 c = 0.5 * (b.bounds.min + b.bounds.max);
    const Vec3 h = 0.5 * (b.bounds.max - b.bounds.min);
    obstacles.push_back({{c.x(), c.y()}, std::hypot(h.x(), h.y())});
  }
  SeatBook book(seats_.size());
  Rng body_rng(mix_seed(seed, 1));
  Rng crowd_rng(mix_seed(seed, 2));

  // Finds `members` adjacent seats of `name` ("*" = any bench or chair) free during [t0, t1].
  auto find_seat = [&](const std::string& name, int members, double t0, double t1,
                       Rng* rng) -> int {
    std::string owner = name;
    int wanted = -1;
    const std::size_t slash = name.find('/');
    if (slash != std::string::npos) {
      owner = name.substr(0, slash);
      wanted = std::atoi(name.c_str() + slash + 1);
    }
    std::vector<int> options;
    int index_in_owner = 0;
    for (std::size_t k = 0; k < seats_.size(); ++k) {
      index_in_owner = (k > 0 && seats_[k].object_id == seats_[k - 1].object_id) ? index_in_owner + 1 : 0;
      if (owner != "*" && seats_[k].owner != owner) continue;
      if (wanted >= 0 && index_in_owner != wanted) continue;
      bool ok = true;
      for (int m = 0; m < members && ok; ++m) {
        const std::size_t s = k + static_cast<std::size_t>(m);
        ok = s < seats_.size() && seats_[s].object_id == seats_[k].object_id && book.is_free(s, t0, t1);
      }
      if (ok) options.push_back(static_cast<int>(k));
    }
    if (options.empty()) return -1;
    if (rng == nullptr) return options.front();
    return options[static_cast<std::size_t>(rng->uniform_int(0, static_cast<int>(options.size()) - 1))];
  };

  auto known_seat_owner = [&](const std::string& name) {
    if (name == "*") return true;
    const std::string owner = name.substr(0, name.find('/'));
    return std::any_of(seats_.begin(), seats_.end(), [&](const Seat& s) { return s.owner == owner; });
  };

  // Executes `spec`'s plan into a new leader track plus follower tracks for its members.
  auto add_person = [&](const PersonSpec& spec, const std::vector<BodyParams>& bodies, Rng* seat_rng) {
    const int group = spec.members > 1 ? static_cast<int>(people_.size()) : -1;
    PersonTrack lead;
    lead.id = add_object(ObjectClass::kPerson, "person_" + std::to_string(objects_.size()));
    lead.body = bodies[0];
    lead.group = group;
    Timeline& tl = lead.timeline;
    double yaw0 = 0.0;
    for (const PlanStep& step : spec.plan) {
      if (step.kind == PlanStep::Kind::kWalk) {
        yaw0 = std::atan2(step.waypoints[0].y_m - spec.start.y_m, step.waypoints[0].x_m - spec.start.x_m);
        break;
      }
    }
    tl.begin(spec.start_s, spec.start, yaw0);
    bool left = false;
    do {
      const double iteration_start = tl.now_s();
      for (const PlanStep& step : spec.plan) {
        switch (step.kind) {
          case PlanStep::Kind::kWalk:
            for (const Xy& p : step.waypoints) walk_around(tl, p, spec.speed_mps, obstacles);
            break;
          case PlanStep::Kind::kStand:
            tl.hold(step.duration_s, Activity::kStanding);
            break;
          case PlanStep::Kind::kSit: {
            if (!known_seat_owner(step.seat)) {
              throw SceneError(scene_.name + ": person plan refers to unknown seat '" + step.seat + "'");
            }
            // Arrival time if we walked straight to the seat; walking is deterministic, so the
            // estimate is close and the booking adds a margin on both sides.
            const double t_arrive = tl.now_s() + 8.0;
            const int seat = find_seat(step.seat, spec.members, tl.now_s(),
                                       t_arrive + step.duration_s + 30.0, seat_rng);
            if (seat < 0) {
              tl.hold(step.duration_s, Activity::kStanding);  // all taken: wait standing instead
              break;
            }
            const Seat& s = seats_[static_cast<std::size_t>(seat)];
            const Xy front{s.position.x_m + kSeatApproachM * std::cos(s.yaw_rad),
                           s.position.y_m + kSeatApproachM * std::sin(s.yaw_rad)};
            walk_around(tl, front, spec.speed_mps, obstacles);
            tl.walk_to(s.position, 0.5 * spec.speed_mps);
            const double t0 = tl.now_s();
            tl.sit(step.duration_s, s.position, s.yaw_rad, seat);
            tl.walk_to(front, 0.5 * spec.speed_mps);
            for (int m = 0; m < spec.members; ++m) {
              book.reserve(static_cast<std::size_t>(seat + m), t0, tl.now_s());
            }
            break;
          }
          case PlanStep::Kind::kLeave:
            tl.vanish();
            left = true;
            break;
        }
        if (left) break;
      }
      if (tl.now_s() <= iteration_start) break;  // a plan that takes no time cannot repeat
    } while (spec.repeat && !left && tl.now_s() < horizon_s);

    const auto lead_index = static_cast<int>(people_.size());
    people_.push_back(std::move(lead));
    for (int m = 1; m < spec.members; ++m) {
      PersonTrack f;
      f.id = add_object(ObjectClass::kPerson, "person_" + std::to_string(objects_.size()));
      f.body = bodies[static_cast<std::size_t>(m)];
      f.group = group;
      f.follow = PersonTrack::Follow::kPerson;
      f.follow_index = lead_index;
      f.member_index = m;
      const double rank = std::ceil(0.5 * m);
      f.follow_offset = {-0.25 * rank, (m % 2 == 1 ? -1.0 : 1.0) * spec.spacing_m * rank};
      people_.push_back(std::move(f));
    }
  };

  auto bodies_for = [&](const PersonSpec& spec) {
    std::vector<BodyParams> bodies;
    for (int m = 0; m < spec.members; ++m) bodies.push_back(make_body(spec.body, body_rng));
    return bodies;
  };

  for (const PersonSpec& spec : scene_.people) add_person(spec, bodies_for(spec), nullptr);

  for (std::size_t i = 0; i < movers_.size(); ++i) {
    if (movers_[i].object_class != ObjectClass::kTrolley || !scene_.movers[i].pusher) continue;
    PersonTrack f;
    f.id = add_object(ObjectClass::kPerson, "person_" + std::to_string(objects_.size()));
    f.body = make_body(BodySpec{}, body_rng);
    f.follow = PersonTrack::Follow::kMover;
    f.follow_index = static_cast<int>(i);
    f.follow_offset = {kPusherOffsetM, 0.0};
    people_.push_back(std::move(f));
  }

  const CrowdSpec& c = scene_.crowd;
  if (c.destinations.empty() || c.entrances.empty()) return;
  auto present_at = [&](double t) {
    int n = 0;
    for (std::size_t i = 0; i < people_.size(); ++i) n += person_present(i, t) ? 1 : 0;
    return n;
  };
  auto pick = [&](const std::vector<Xy>& points, double jitter) {
    const Xy p = points[static_cast<std::size_t>(crowd_rng.uniform_int(0, static_cast<int>(points.size()) - 1))];
    return Xy{p.x_m + crowd_rng.uniform(-jitter, jitter), p.y_m + crowd_rng.uniform(-jitter, jitter)};
  };
  const double mean_gap_s = c.arrivals_per_min > 0.0 ? 60.0 / c.arrivals_per_min : 0.0;
  double t = 0.0;
  for (int n = 0;; ++n) {
    const bool initial = n < c.initial;
    if (!initial) {
      if (mean_gap_s <= 0.0) break;
      t += crowd_rng.uniform(0.3, 1.7) * mean_gap_s;
      if (t >= horizon_s) break;
    }
    PersonSpec spec;
    spec.members = crowd_rng.bernoulli(c.group_probability) ? crowd_rng.uniform_int(2, 3) : 1;
    spec.start_s = initial ? 0.0 : t;
    spec.start = initial ? pick(c.destinations, c.jitter_m) : pick(c.entrances, 0.3);
    spec.speed_mps = crowd_rng.uniform(c.speed_mps.lo, c.speed_mps.hi);
    const int visits = crowd_rng.uniform_int(static_cast<int>(c.visits.lo), static_cast<int>(c.visits.hi));
    for (int v = 0; v < visits; ++v) {
      PlanStep walk;
      walk.waypoints.push_back(pick(c.destinations, c.jitter_m));
      spec.plan.push_back(walk);
      const double r = crowd_rng.uniform();
      PlanStep stay;
      if (r < c.sit_probability) {
        stay.kind = PlanStep::Kind::kSit;
        stay.seat = "*";
        stay.duration_s = crowd_rng.uniform(c.sit_s.lo, c.sit_s.hi);
        spec.plan.push_back(stay);
      } else if (r < c.sit_probability + c.stand_probability) {
        stay.kind = PlanStep::Kind::kStand;
        stay.duration_s = crowd_rng.uniform(c.stand_s.lo, c.stand_s.hi);
        spec.plan.push_back(stay);
      }
    }
    PlanStep exit;
    exit.waypoints.push_back(pick(c.entrances, 0.3));
    spec.plan.push_back(exit);
    spec.plan.push_back(PlanStep{PlanStep::Kind::kLeave, {}, 0.0, {}});
    const std::vector<BodyParams> bodies = bodies_for(spec);
    if (!initial && present_at(t) + spec.members > c.max_present) continue;
    add_person(spec, bodies, &crowd_rng);
  }
}

}  // namespace motl::sim
