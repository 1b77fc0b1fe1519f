#include "motl/sim/xtion_truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace motl::sim {
namespace {

constexpr const char* kFrameLinePrefix = "{\"xtion_frame\":";

std::string vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.3f,%.3f,%.3f]", v.x(), v.y(), v.z());
  return buf;
}

// A person posed at the frame's exposure, with what the pixel pass needs.
struct Posed {
  std::size_t index = 0;
  std::vector<Primitive> prims;  // world frame
  Vec3 head_centre = Vec3::Zero();
  Vec3 head_top = Vec3::Zero();
  double region_z = 0.0;  // head and shoulders: world z at or above this
  UpperBodyTruth truth;
};

// Head-and-shoulders pixels the person alone would give (unoccluded, uncropped), sampled on a grid
// over the projected box of the region.
std::uint32_t expected_head_shoulders(const Posed& p, const XtionRenderer& renderer, const Pose3& camera) {
  Aabb region;
  for (const Primitive& prim : p.prims) {
    Aabb b = bounds(prim);
    if (b.max.z() < p.region_z) continue;
    b.min.z() = std::max(b.min.z(), p.region_z);
    region.extend(b);
  }
  if (region.empty()) return 0;
  const CameraIntrinsics& k = renderer.intrinsics();
  const double w = renderer.spec().width;
  const double h = renderer.spec().height;
  const Eigen::Matrix3d optical_from_world = (camera.rotation * body_from_optical()).transpose();
  double u_lo = std::numeric_limits<double>::infinity();
  double u_hi = -u_lo;
  double v_lo = u_lo;
  double v_hi = -u_lo;
  bool behind = false;
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner((i & 1) ? region.max.x() : region.min.x(), (i & 2) ? region.max.y() : region.min.y(),
                      (i & 4) ? region.max.z() : region.min.z());
    const Vec3 c = optical_from_world * (corner - camera.translation);
    if (c.z() < 0.01) {
      behind = true;
      continue;
    }
    const double u = k.fx * c.x() / c.z() + k.cx;
    const double v = k.fy * c.y() / c.z() + k.cy;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
  }
  // A box reaching behind the camera spans everything in front of it; so does one whose corners
  // were all behind (then nothing of it is in view and the count stays 0 anyway).
  if (behind) {
    u_lo = -w;
    u_hi = 2.0 * w;
    v_lo = -h;
    v_hi = 2.0 * h;
  }
  u_lo = std::max(std::floor(u_lo), -w);
  u_hi = std::min(std::ceil(u_hi), 2.0 * w);
  v_lo = std::max(std::floor(v_lo), -h);
  v_hi = std::min(std::ceil(v_hi), 2.0 * h);
  if (u_hi < u_lo || v_hi < v_lo) return 0;
  const double area = (u_hi - u_lo + 1.0) * (v_hi - v_lo + 1.0);
  const double stride = std::max(1.0, std::ceil(std::sqrt(area / kMaxExpectedSamples)));
  const double min_z = renderer.spec().min_range_m;
  const double max_z = renderer.spec().max_range_m;
  std::uint32_t count = 0;
  for (double v = v_lo; v <= v_hi; v += stride) {
    for (double u = u_lo; u <= u_hi; u += stride) {
      const Vec3 ray = renderer.pixel_ray(u, v);
      const Vec3 d = camera.rotation * ray;
      double best = max_z / ray.x() + 1.0;
      bool hit = false;
      for (const Primitive& prim : p.prims) {
        double t = 0.0;
        if (intersect(prim, camera.translation, d, best, t)) {
          best = t;
          hit = true;
        }
      }
      if (!hit) continue;
      const double depth = best * ray.x();
      const double z = camera.translation.z() + best * d.z();
      if (z >= p.region_z && depth >= min_z && depth <= max_z) ++count;
    }
  }
  return static_cast<std::uint32_t>(std::lround(count * stride * stride));
}

}  // namespace

std::vector<UpperBodyTruth> upper_body_truth(const World& world, const XtionRenderer& renderer,
                                             const RenderedDepthFrame& frame) {
  const double t_s = renderer.sim_time_s(frame.stamp_ns);
  const Pose3& camera = frame.camera_pose;
  const Eigen::Matrix3d world_from_optical = camera.rotation * body_from_optical();
  const Eigen::Matrix3d optical_from_world = world_from_optical.transpose();
  const Pose2 robot = world.robot_pose(t_s);
  const Eigen::Matrix3d robot_from_world =
      Eigen::AngleAxisd(-robot.yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  const CameraIntrinsics& k = frame.image.intrinsics;
  const int w = frame.image.width;
  const int h = frame.image.height;
  const auto in_image = [&](const Vec3& c, double& u, double& v) {
    if (c.z() <= 0.0) return false;
    u = k.fx * c.x() / c.z() + k.cx;
    v = k.fy * c.y() / c.z() + k.cy;
    return u >= -0.5 && u < w - 0.5 && v >= -0.5 && v < h - 0.5;
  };

  // Everyone present, posed at the exposure; object id -> slot.
  std::vector<Posed> posed;
  std::vector<int> slot_of(world.objects().size(), -1);
  const auto& people = world.people();
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (!world.person_present(i, t_s)) continue;
    Posed p;
    p.index = i;
    world.pose_person(i, t_s, p.prims);
    for (const Primitive& prim : p.prims) {
      if (prim.part == Part::kHead) {
        p.head_centre = prim.a;
        p.head_top = prim.a + Vec3(0.0, 0.0, prim.radius_m);
      }
    }
    p.region_z = p.head_top.z() - kHeadShouldersDrop * people[i].body.height_m;
    p.truth.person = people[i].id;
    p.truth.activity = world.person_placement(i, t_s).activity;
    if (people[i].id < slot_of.size()) slot_of[people[i].id] = static_cast<int>(posed.size());
    posed.push_back(std::move(p));
  }

  // The frame's pixels, back-projected from their depth for the head-and-shoulders test.
  std::size_t q = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u, ++q) {
      const std::uint16_t id = frame.object_id[q];
      if (id == kNoObject || id >= slot_of.size() || slot_of[id] < 0) continue;
      Posed& p = posed[static_cast<std::size_t>(slot_of[id])];
      ++p.truth.pixels;
      if (frame.part[q] == Part::kHead) ++p.truth.head_pixels;
      const double z = frame.image.depth_mm[q] * 1e-3;
      const Vec3 optical((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
      const Vec3 point = world_from_optical * optical + camera.translation;
      if (point.z() >= p.region_z) ++p.truth.head_shoulders_pixels;
    }
  }

  std::vector<UpperBodyTruth> out;
  const XtionSpec& spec = renderer.spec();
  for (Posed& p : posed) {
    UpperBodyTruth& t = p.truth;
    const Vec3 centre = optical_from_world * (p.head_centre - camera.translation);
    t.head_in_image = in_image(centre, t.head_u, t.head_v);
    if (t.pixels == 0 && !t.head_in_image) continue;
    if (!t.head_in_image) {
      t.head_u = 0.0;
      t.head_v = 0.0;
    }
    t.head_top_optical = optical_from_world * (p.head_top - camera.translation);
    t.head_top_robot = robot_from_world * (p.head_top - Vec3(robot.x_m, robot.y_m, 0.0));
    double top_u = 0.0;
    double top_v = 0.0;
    t.head_top_in_image = in_image(t.head_top_optical, top_u, top_v);
    t.distance_m = centre.norm();
    t.depth_m = centre.z();
    t.head_shoulders_expected = expected_head_shoulders(p, renderer, camera);
    const double needed = std::max(static_cast<double>(kMinHeadShouldersPixels),
                                   kDetectableFraction * t.head_shoulders_expected);
    t.detectable = t.head_top_in_image && t.depth_m >= spec.min_range_m && t.depth_m <= spec.max_range_m &&
                   t.head_shoulders_pixels >= needed;
    out.push_back(t);
  }
  return out;
}

std::string xtion_truth_line(const RenderedDepthFrame& frame, const std::vector<UpperBodyTruth>& people) {
  const Eigen::Matrix3d& r = frame.camera_pose.rotation;  // R = Rz(yaw) Ry(pitch) Rx(roll)
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%.5f,%.5f,%.5f]", std::atan2(r(1, 0), r(0, 0)),
                std::asin(std::clamp(-r(2, 0), -1.0, 1.0)), std::atan2(r(2, 1), r(2, 2)));
  std::string line = std::string(kFrameLinePrefix) + std::to_string(frame.index) +
                     ",\"stamp_ns\":" + std::to_string(frame.stamp_ns) +
                     ",\"device_timestamp_us\":" + std::to_string(frame.device_timestamp_us) +
                     ",\"camera\":{\"position\":" + vec(frame.camera_pose.translation) +
                     ",\"yaw_pitch_roll_rad\":" + buf + "},\"people\":[";
  bool first = true;
  for (const UpperBodyTruth& t : people) {
    std::snprintf(buf, sizeof buf, "{\"person\":%u,\"state\":\"%s\",\"distance_m\":%.3f,\"depth_m\":%.3f", t.person,
                  to_string(t.activity), t.distance_m, t.depth_m);
    line += (first ? "" : ",") + std::string(buf);
    first = false;
    line += ",\"head_top_robot\":" + vec(t.head_top_robot) + ",\"head_top_optical\":" + vec(t.head_top_optical);
    if (t.head_in_image) {
      std::snprintf(buf, sizeof buf, ",\"head_uv\":[%.1f,%.1f]", t.head_u, t.head_v);
      line += buf;
    } else {
      line += ",\"head_uv\":null";
    }
    std::snprintf(buf, sizeof buf,
                  ",\"pixels\":%u,\"head_pixels\":%u,\"head_shoulders_pixels\":%u,\"head_shoulders_expected\":%u,"
                  "\"detectable\":%s}",
                  t.pixels, t.head_pixels, t.head_shoulders_pixels, t.head_shoulders_expected,
                  t.detectable ? "true" : "false");
    line += buf;
  }
  line += "]}\n";
  return line;
}

XtionTruthWriter::XtionTruthWriter(const World& world, const XtionRenderer& renderer, std::ostream& out)
    : world_(world), renderer_(renderer), out_(out) {}

void XtionTruthWriter::add(const RenderedDepthFrame& frame) {
  out_ << xtion_truth_line(frame, upper_body_truth(world_, renderer_, frame));
}

}  // namespace motl::sim
