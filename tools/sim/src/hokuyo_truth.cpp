#include "motl/sim/hokuyo_truth.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace motl::sim {
namespace {

constexpr std::size_t kScanHeaderBytes = 16;
constexpr std::size_t kStepBytes = 4;
constexpr const char* kScanLinePrefix = "{\"hokuyo_scan\":";

void put(std::vector<std::uint8_t>& b, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::vector<std::uint8_t> header(std::uint64_t scans) {
  std::vector<std::uint8_t> b(kHokuyoHitsMagic, kHokuyoHitsMagic + 8);
  put(b, kHokuyoHitsVersion, 4);
  put(b, kHokuyoHitsHeaderBytes, 4);
  put(b, Utm30lxRenderer::kSteps, 4);
  put(b, 0, 4);
  put(b, scans, 8);
  return b;
}

const char* side_name(Side s) { return s == Side::kLeft ? "left" : "right"; }

// Where the leg (its thigh and shin capsules, world frame) crosses the plane z = plane_z; the
// point of the leg nearest to the plane when it does not (a foot lifted above a low plane).
Vec3 leg_crossing(const std::vector<Primitive>& prims, Side side, double plane_z) {
  Vec3 nearest = Vec3::Zero();
  double nearest_dz = std::numeric_limits<double>::infinity();
  for (const Primitive& p : prims) {
    if (p.shape != Shape::kCapsule || leg_side(p.part) != side) continue;
    const double lo = std::min(p.a.z(), p.b.z());
    const double hi = std::max(p.a.z(), p.b.z());
    if (plane_z >= lo && plane_z <= hi && hi > lo) {
      return p.a + (plane_z - p.a.z()) / (p.b.z() - p.a.z()) * (p.b - p.a);
    }
    for (const Vec3& end : {p.a, p.b}) {
      if (std::abs(end.z() - plane_z) < nearest_dz) {
        nearest_dz = std::abs(end.z() - plane_z);
        nearest = end;
      }
    }
  }
  return nearest;
}

}  // namespace

HokuyoHitsWriter::HokuyoHitsWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create Hokuyo hits file");
  const auto h = header(0);
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) throw std::runtime_error(path + ": write failed");
}

HokuyoHitsWriter::~HokuyoHitsWriter() {
  try {
    close();
  } catch (...) {  // destructors do not throw; close() explicitly to see errors
  }
}

void HokuyoHitsWriter::add(const RenderedScan& scan) {
  if (scan.hits.size() != Utm30lxRenderer::kSteps) {
    throw std::invalid_argument(path_ + ": a scan must have " + std::to_string(Utm30lxRenderer::kSteps) + " steps");
  }
  buffer_.clear();
  put(buffer_, static_cast<std::uint32_t>(scan.index), 4);
  put(buffer_, scan.timestamp_ms, 4);
  put(buffer_, static_cast<std::uint64_t>(scan.stamp_ns), 8);
  for (const StepHit& h : scan.hits) {
    put(buffer_, h.object_id, 2);
    buffer_.push_back(static_cast<std::uint8_t>(h.object_class));
    buffer_.push_back(static_cast<std::uint8_t>(h.part));
  }
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw std::runtime_error(path_ + ": write failed");
  }
  ++scans_;
}

void HokuyoHitsWriter::close() {
  if (file_ == nullptr) return;
  const auto h = header(scans_);
  const bool ok = std::fseek(file_, 0, SEEK_SET) == 0 && std::fwrite(h.data(), 1, h.size(), file_) == h.size();
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw std::runtime_error(path_ + ": write failed");
}

std::vector<LegTruth> leg_truth(const World& world, const Utm30lxRenderer& renderer, const RenderedScan& scan) {
  // People hit, in the order of their first step.
  std::vector<std::uint32_t> hit_people;
  for (const StepHit& h : scan.hits) {
    if (h.object_class != ObjectClass::kPerson) continue;
    if (std::find(hit_people.begin(), hit_people.end(), h.object_id) == hit_people.end()) {
      hit_people.push_back(h.object_id);
    }
  }
  std::vector<LegTruth> legs;
  if (hit_people.empty()) return legs;
  const TimeNs mid_ns = scan.stamp_ns + Utm30lxRenderer::step_offset_ns(Utm30lxRenderer::kSteps / 2);
  const double t_s = renderer.sim_time_s(mid_ns);
  const Pose3& sensor = scan.sensor_pose;
  const double plane_z = sensor.translation.z();
  std::vector<Primitive> prims;
  for (const std::uint32_t id : hit_people) {
    const auto& people = world.people();
    std::size_t index = people.size();
    for (std::size_t i = 0; i < people.size(); ++i) {
      if (people[i].id == id) index = i;
    }
    prims.clear();
    Activity activity = Activity::kStanding;
    if (index < people.size()) {
      world.pose_person(index, t_s, prims);
      activity = world.person_placement(index, t_s).activity;
    }
    for (const Side side : {Side::kLeft, Side::kRight}) {
      LegTruth leg;
      leg.person = id;
      leg.side = side;
      leg.activity = activity;
      const Vec3 w = leg_crossing(prims, side, plane_z);
      const Vec3 s = sensor.rotation.transpose() * (w - sensor.translation);
      leg.world = {w.x(), w.y()};
      leg.sensor = {s.x(), s.y()};
      for (std::size_t step = 0; step < scan.hits.size(); ++step) {
        const StepHit& h = scan.hits[step];
        if (h.object_id != id || h.object_class != ObjectClass::kPerson || leg_side(h.part) != side) continue;
        ++leg.returns;
        const auto st = static_cast<std::uint16_t>(step);
        if (!leg.steps.empty() && leg.steps.back()[1] + 1 == st) {
          leg.steps.back()[1] = st;
        } else {
          leg.steps.push_back({st, st});
        }
      }
      legs.push_back(std::move(leg));
    }
  }
  return legs;
}

HokuyoTruthWriter::HokuyoTruthWriter(const World& world, const Utm30lxRenderer& renderer, std::ostream& out)
    : world_(world), renderer_(renderer), out_(out) {}

void HokuyoTruthWriter::add(const RenderedScan& scan) {
  std::string line = std::string(kScanLinePrefix) + std::to_string(scan.index) +
                     ",\"stamp_ns\":" + std::to_string(scan.stamp_ns) +
                     ",\"first_step_ns\":" + std::to_string(scan.first_step_ns) +
                     ",\"timestamp_ms\":" + std::to_string(scan.timestamp_ms) + ",\"legs\":[";
  bool first = true;
  for (const LegTruth& leg : leg_truth(world_, renderer_, scan)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "{\"person\":%u,\"leg\":\"%s\",\"state\":\"%s\",\"steps\":[", leg.person,
                  side_name(leg.side), to_string(leg.activity));
    line += (first ? "" : ",") + std::string(buf);
    first = false;
    for (std::size_t k = 0; k < leg.steps.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%s[%u,%u]", k == 0 ? "" : ",", leg.steps[k][0], leg.steps[k][1]);
      line += buf;
    }
    std::snprintf(buf, sizeof buf, "],\"returns\":%u,\"world_xy\":[%.3f,%.3f],\"sensor_xy\":[%.3f,%.3f]}",
                  leg.returns, leg.world.x_m, leg.world.y_m, leg.sensor.x_m, leg.sensor.y_m);
    line += buf;
  }
  line += "]}\n";
  out_ << line;
}

HokuyoTruthReader::HokuyoTruthReader(const std::string& dir) : path_(dir + "/hokuyo_hits.bin") {
  file_ = std::fopen(path_.c_str(), "rb");
  if (file_ == nullptr) throw std::runtime_error(path_ + ": cannot open");
  std::uint8_t h[kHokuyoHitsHeaderBytes];
  const bool whole = std::fread(h, 1, sizeof h, file_) == sizeof h;
  std::string why;
  if (!whole || std::memcmp(h, kHokuyoHitsMagic, 8) != 0) {
    why = "not a Hokuyo hits file (no MOTLHKHT header)";
  } else if (get(h + 8, 4) != kHokuyoHitsVersion) {
    why = "version " + std::to_string(get(h + 8, 4)) + " is not supported (only 1)";
  } else if (get(h + 12, 4) < kHokuyoHitsHeaderBytes || get(h + 16, 4) == 0 || get(h + 16, 4) > 65535) {
    why = "corrupt header";
  } else if (get(h + 12, 4) > kHokuyoHitsHeaderBytes &&
             std::fseek(file_, static_cast<long>(get(h + 12, 4)), SEEK_SET) != 0) {
    why = "cannot seek past the header";
  }
  if (!why.empty()) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path_ + ": " + why);
  }
  steps_ = static_cast<std::uint32_t>(get(h + 16, 4));
  scans_ = get(h + 24, 8);
  truth_.open(dir + "/truth.jsonl", std::ios::binary);  // optional
}

HokuyoTruthReader::~HokuyoTruthReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool HokuyoTruthReader::fail(const std::string& what) {
  error_ = what;
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  return false;
}

bool HokuyoTruthReader::next(HokuyoScanTruth& out) {
  if (file_ == nullptr || read_ >= scans_) return false;
  buffer_.resize(kScanHeaderBytes + kStepBytes * steps_);
  const std::size_t got = std::fread(buffer_.data(), 1, buffer_.size(), file_);
  if (got < buffer_.size()) {
    return fail(path_ + ": scan " + std::to_string(read_) + ": truncated (" + std::to_string(got) + " of " +
                std::to_string(buffer_.size()) + " bytes; the header announces " + std::to_string(scans_) + " scans)");
  }
  const std::uint8_t* p = buffer_.data();
  out.index = static_cast<std::uint32_t>(get(p, 4));
  out.timestamp_ms = static_cast<std::uint32_t>(get(p + 4, 4));
  out.stamp_ns = static_cast<TimeNs>(get(p + 8, 8));
  out.steps.resize(steps_);
  for (std::uint32_t k = 0; k < steps_; ++k) {
    const std::uint8_t* e = p + kScanHeaderBytes + kStepBytes * k;
    out.steps[k] = StepHit{static_cast<std::uint16_t>(get(e, 2)), static_cast<ObjectClass>(e[2]),
                           static_cast<Part>(e[3])};
  }
  ++read_;
  return read_legs(out.index, out.legs);
}

bool HokuyoTruthReader::read_legs(std::uint32_t index, std::vector<LegTruth>& legs) {
  legs.clear();
  if (!truth_.is_open()) return true;
  const std::size_t prefix = std::strlen(kScanLinePrefix);
  for (;;) {
    if (!line_pending_) {
      if (!std::getline(truth_, line_)) return true;  // no more scan lines: nobody hit
      if (line_.compare(0, prefix, kScanLinePrefix) != 0) continue;  // a VLP-16 revolution
      line_pending_ = true;
    }
    const unsigned long long n = std::strtoull(line_.c_str() + prefix, nullptr, 10);
    if (n < index) {  // a line of a scan before this one (hits file and truth cut differently)
      line_pending_ = false;
      continue;
    }
    if (n > index) return true;  // this scan has no line
    line_pending_ = false;
    try {
      const YAML::Node root = YAML::Load(line_);  // JSON is YAML's flow style
      for (const YAML::Node& l : root["legs"]) {
        LegTruth leg;
        leg.person = l["person"].as<std::uint32_t>();
        const std::string side = l["leg"].as<std::string>();
        leg.side = side == "left" ? Side::kLeft : side == "right" ? Side::kRight : Side::kNone;
        const std::string state = l["state"].as<std::string>();
        leg.activity = state == "walking" ? Activity::kWalking
                       : state == "sitting" ? Activity::kSitting
                                            : Activity::kStanding;
        for (const YAML::Node& run : l["steps"]) {
          leg.steps.push_back({run[0].as<std::uint16_t>(), run[1].as<std::uint16_t>()});
        }
        leg.returns = l["returns"].as<std::uint32_t>();
        leg.world = {l["world_xy"][0].as<double>(), l["world_xy"][1].as<double>()};
        leg.sensor = {l["sensor_xy"][0].as<double>(), l["sensor_xy"][1].as<double>()};
        legs.push_back(std::move(leg));
      }
    } catch (const YAML::Exception& e) {
      return fail("truth.jsonl: scan " + std::to_string(index) + ": malformed line: " + e.what());
    }
    return true;
  }
}

}  // namespace motl::sim
