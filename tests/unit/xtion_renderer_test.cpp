// Simulated ASUS Xtion PRO LIVE: scene section, intrinsics, depth against the geometry, the
// 0.8–3.5 m range, noise, edge holes, ray_step, determinism and timing, and the upper-body truth
// (detectable near, not far, occluded behind someone, the default mount's view).

#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "motl/sim/scene.hpp"
#include "motl/sim/world.hpp"
#include "motl/sim/xtion_renderer.hpp"
#include "motl/sim/xtion_truth.hpp"

namespace motl::sim {
namespace {

const std::string kScenes = std::string(MOTL_SOURCE_DIR) + "/config/scenes/";
constexpr TimeNs kStartNs = 1767268800LL * kNsPerS;  // 2026-01-01T12:00:00Z
constexpr double kCameraX = 0.20;                    // the default mount, robot at the origin facing +x

std::string person_yaml(double x, double y, double height_m) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "  - start: [%.3f, %.3f]\n    body: {height_m: %.3f, width_scale: 1.0}\n    plan:\n"
                "      - stand: 100\n",
                x, y, height_m);
  return buf;
}

// People (list items from person_yaml), optional statics, the robot at the origin and the Xtion
// settings `xtion` (indented two spaces) appended to its section.
Scene make_scene(const std::string& people, const std::string& statics = "", const std::string& xtion = "") {
  std::string yaml = "name: xtion\n";
  if (!statics.empty()) yaml += "statics:\n" + statics;
  if (!people.empty()) yaml += "people:\n" + people;
  yaml += "robot:\n  path: [[0, 0]]\nxtion:\n  enabled: true\n" + xtion;
  return parse_scene(yaml, "xtion.yaml");
}

const char* kNoNoise = "  depth_noise_per_m: 0\n  edge_hole_probability: 0\n";

std::size_t at(const RenderedDepthFrame& f, int u, int v) {
  return static_cast<std::size_t>(v) * static_cast<std::size_t>(f.image.width) + static_cast<std::size_t>(u);
}

// Where the camera sees a world point (optical frame, then the pinhole).
bool project(const XtionRenderer& r, const Pose3& camera, const Vec3& p, double& u, double& v) {
  const Vec3 c = (camera.rotation * body_from_optical()).transpose() * (p - camera.translation);
  if (c.z() <= 0.0) return false;
  u = r.intrinsics().fx * c.x() / c.z() + r.intrinsics().cx;
  v = r.intrinsics().fy * c.y() / c.z() + r.intrinsics().cy;
  return true;
}

const Primitive& head_of(const std::vector<Primitive>& prims) {
  for (const Primitive& p : prims) {
    if (p.part == Part::kHead) return p;
  }
  return prims.front();
}

TEST(XtionSceneTest, SectionParsesWithDefaultsAndErrors) {
  const Scene empty = load_scene_file(kScenes + "empty.yaml");
  EXPECT_FALSE(empty.xtion.enabled);  // off unless asked for
  EXPECT_EQ(empty.xtion.width, 640);
  EXPECT_EQ(empty.xtion.height, 480);
  EXPECT_EQ(empty.xtion.fps, 30);
  EXPECT_DOUBLE_EQ(empty.xtion.hfov_rad, 1.017074704);
  EXPECT_DOUBLE_EQ(empty.xtion.min_range_m, 0.8);
  EXPECT_DOUBLE_EQ(empty.xtion.max_range_m, 3.5);
  const Scene s = parse_scene(
      "xtion:\n  enabled: false\n  mount: {z_m: 1.2, pitch_deg: 10}\n  width: 320\n  height: 240\n  fps: 60\n"
      "  hfov_deg: 58\n  depth_noise_per_m: 0.002\n  ray_step: 2\n  transport_delay_ms: 10\n",
      "t.yaml");
  EXPECT_FALSE(s.xtion.enabled);
  EXPECT_DOUBLE_EQ(s.xtion.mount.z_m, 1.2);
  EXPECT_NEAR(s.xtion.mount.pitch_rad, 10.0 * kDegToRad, 1e-12);
  EXPECT_EQ(s.xtion.width, 320);
  EXPECT_EQ(s.xtion.fps, 60);
  EXPECT_NEAR(s.xtion.hfov_rad, 58.0 * kDegToRad, 1e-12);
  EXPECT_EQ(s.xtion.ray_step, 2);
  try {
    parse_scene("xtion:\n  max_range: 3\n", "t.yaml");
    FAIL() << "unknown key accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("xtion.max_range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_scene("xtion:\n  min_range_m: 3\n  max_range_m: 2\n", "t.yaml"), SceneError);
  EXPECT_THROW(parse_scene("xtion:\n  edge_hole_probability: 1.5\n", "t.yaml"), SceneError);
}

TEST(XtionRendererTest, IntrinsicsMatchTheFov) {
  const Scene scene = make_scene("");
  const World world(scene, 1, 10.0);
  XtionRenderer r(world, scene.xtion, kStartNs, 1);
  const CameraIntrinsics k = intrinsics_from_fov(640, 480, 1.017074704, 0.791989565);
  RenderedDepthFrame f;
  r.render(f);
  EXPECT_EQ(f.image.width, 640);
  EXPECT_EQ(f.image.height, 480);
  EXPECT_DOUBLE_EQ(f.image.intrinsics.fx, k.fx);
  EXPECT_DOUBLE_EQ(f.image.intrinsics.fy, k.fy);
  EXPECT_DOUBLE_EQ(f.image.intrinsics.cx, k.cx);
  EXPECT_DOUBLE_EQ(f.image.intrinsics.cy, k.cy);
  EXPECT_NEAR(k.fx, 574.05, 0.01);  // f = 320 / tan(58.27° / 2)
  // The image corners' rays span the FOV.
  const Vec3 left = r.pixel_ray(-0.5, k.cy);
  EXPECT_NEAR(2.0 * std::atan2(left.y(), left.x()), 1.017074704, 1e-3);
  const Vec3 top = r.pixel_ray(k.cx, -0.5);
  EXPECT_NEAR(2.0 * std::atan2(top.z(), top.x()), 0.791989565, 1e-3);
  // An empty scene: the floor is never nearer than 3.5 m in depth from 1.59 m (it enters the
  // image at 1.59 m / tan(22.7°) = 3.8 m), so the frame has no data at all.
  std::size_t data = 0;
  for (std::size_t i = 0; i < f.image.depth_mm.size(); ++i) {
    data += f.image.depth_mm[i] != 0;
    EXPECT_EQ(f.object_id[i], kNoObject);
  }
  EXPECT_EQ(data, 0u);
}

TEST(XtionRendererTest, PersonAtTwoMetresHasItsDepthAndTheBackgroundBeyondRangeIsEmpty) {
  // A wall 4 m away in depth: beyond max_range_m, so the person is alone in the image.
  const Scene scene = make_scene(person_yaml(kCameraX + 2.0, 0.0, 1.8),
                                 "  - {type: wall, from: [4.3, -6], to: [4.3, 6], height_m: 3}\n", kNoNoise);
  const World world(scene, 1, 10.0);
  XtionRenderer r(world, scene.xtion, kStartNs, 1);
  RenderedDepthFrame f;
  r.render(f);
  std::vector<Primitive> prims;
  world.pose_person(0, r.sim_time_s(f.stamp_ns), prims);
  const std::uint32_t person = world.people()[0].id;

  // The head centre's pixel sees the front of the head sphere: intersect it analytically.
  const Primitive& head = head_of(prims);
  double u = 0.0;
  double v = 0.0;
  ASSERT_TRUE(project(r, f.camera_pose, head.a, u, v));
  const int hu = static_cast<int>(std::lround(u));
  const int hv = static_cast<int>(std::lround(v));
  const Vec3 ray = r.pixel_ray(hu, hv);
  const Vec3 d = f.camera_pose.rotation * ray;
  const Vec3 oc = f.camera_pose.translation - head.a;
  const double b = oc.dot(d);
  const double t = -b - std::sqrt(b * b - (oc.squaredNorm() - head.radius_m * head.radius_m));
  EXPECT_NEAR(f.image.at(hu, hv) * 1e-3, t * ray.x(), 0.0006);
  EXPECT_EQ(f.object_id[at(f, hu, hv)], person);
  EXPECT_EQ(f.part[at(f, hu, hv)], Part::kHead);
  // The torso at its centre height: the ellipsoid's front (semi-axis 0.11 m), ~1.89 m.
  for (const Primitive& p : prims) {
    if (p.part != Part::kTorso) continue;
    ASSERT_TRUE(project(r, f.camera_pose, p.a, u, v));
    const std::uint16_t mm = f.image.at(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
    EXPECT_NEAR(mm * 1e-3, p.a.x() - p.b.x() - kCameraX, 0.003);
  }
  // Every pixel with data is on the person, between 1.8 and 2.3 m; the wall and the floor
  // beyond 3.5 m give none, and object ids follow the data.
  std::size_t on_person = 0;
  for (std::size_t i = 0; i < f.image.depth_mm.size(); ++i) {
    const std::uint16_t mm = f.image.depth_mm[i];
    if (mm == 0) {
      EXPECT_EQ(f.object_id[i], kNoObject);
      continue;
    }
    ++on_person;
    EXPECT_EQ(f.object_id[i], person);
    EXPECT_GE(mm, 1800);
    EXPECT_LE(mm, 2300);
  }
  EXPECT_GT(on_person, 20000u);  // ~0.5 m × 1.2 m of body at 2 m, f = 574 px

  // The same with the wall at 3 m in depth: now the wall is in the image.
  const Scene near_wall = make_scene(person_yaml(kCameraX + 2.0, 0.0, 1.8),
                                     "  - {type: wall, from: [3.3, -6], to: [3.3, 6], height_m: 3}\n", kNoNoise);
  const World world2(near_wall, 1, 10.0);
  XtionRenderer r2(world2, near_wall.xtion, kStartNs, 1);
  r2.render(f);
  EXPECT_EQ(f.image.at(5, 240), 3000);  // the wall's face at x = 3.2 m, 3.0 m from the camera
}

TEST(XtionRendererTest, SurfacesNearerThanMinRangeGiveNoData) {
  // A person whose front is ~0.5 m from the camera and a wall at 3 m behind: the person's pixels
  // are 0, the wall's around them are not.
  const Scene scene = make_scene(person_yaml(kCameraX + 0.6, 0.0, 1.8),
                                 "  - {type: wall, from: [3.3, -6], to: [3.3, 6], height_m: 3}\n", kNoNoise);
  const World world(scene, 1, 10.0);
  XtionRenderer r(world, scene.xtion, kStartNs, 1);
  RenderedDepthFrame f;
  r.render(f);
  const std::uint32_t person = world.people()[0].id;
  std::size_t wall = 0;
  for (std::size_t i = 0; i < f.image.depth_mm.size(); ++i) {
    EXPECT_NE(f.object_id[i], person);
    if (f.image.depth_mm[i] != 0) {
      ++wall;
      EXPECT_GE(f.image.depth_mm[i], 800);
    }
  }
  EXPECT_EQ(f.image.at(320, 240), 0);  // the torso, 0.5 m away
  EXPECT_GT(wall, 10000u);
}

TEST(XtionRendererTest, DepthNoiseGrowsWithTheSquareOfDepth) {
  // A wall filling the view 2.9 m away: σ = 1.425e-3 · 2.9² = 12.0 mm.
  const Scene scene = make_scene("", "  - {type: wall, from: [3.2, -6], to: [3.2, 6], height_m: 4}\n");
  const World world(scene, 1, 10.0);
  XtionRenderer r(world, scene.xtion, kStartNs, 7);
  RenderedDepthFrame f;
  r.render(f);
  double sum = 0.0;
  double sum2 = 0.0;
  double n = 0.0;
  for (int v = 200; v < 280; ++v) {  // rows around the axis: depth 2.9 m on the plane
    for (int u = 0; u < 640; ++u) {
      const double mm = f.image.at(u, v);
      ASSERT_GT(mm, 0.0);
      sum += mm;
      sum2 += mm * mm;
      n += 1.0;
    }
  }
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 2900.0, 0.5);
  EXPECT_NEAR(sigma, 1.425e-3 * 2.9 * 2.9 * 1e3, 0.3);
}

TEST(XtionRendererTest, DepthEdgesLoseThePixelsOnBothSides) {
  const std::string wall = "  - {type: wall, from: [3.3, -6], to: [3.3, 6], height_m: 3}\n";
  const Scene keep = make_scene(person_yaml(kCameraX + 2.0, 0.0, 1.8), wall, "  edge_hole_probability: 0\n");
  const Scene drop = make_scene(person_yaml(kCameraX + 2.0, 0.0, 1.8), wall, "  edge_hole_probability: 1\n");
  const World world_keep(keep, 1, 10.0);
  const World world_drop(drop, 1, 10.0);
  XtionRenderer rk(world_keep, keep.xtion, kStartNs, 1);
  XtionRenderer rd(world_drop, drop.xtion, kStartNs, 1);
  RenderedDepthFrame fk;
  RenderedDepthFrame fd;
  rk.render(fk);
  rd.render(fd);
  std::size_t holes = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u + 1 < 640; ++u) {
      const std::size_t i = at(fd, u, v);
      holes += fk.image.depth_mm[i] != 0 && fd.image.depth_mm[i] == 0;
      // With certain holes no pixel of the person touches a pixel of the wall.
      if (fd.object_id[i] != kNoObject && fd.object_id[i + 1] != kNoObject) {
        EXPECT_EQ(fd.object_id[i], fd.object_id[i + 1]) << u << "," << v;
      }
    }
  }
  EXPECT_GT(holes, 1000u);  // the silhouette's perimeter, on both sides
  EXPECT_LT(holes, 20000u);
}

TEST(XtionRendererTest, RayStepKeepsSilhouettesAndCastsFewerRays) {
  const std::string people = person_yaml(kCameraX + 1.5, 0.3, 1.8) + person_yaml(kCameraX + 2.6, -0.5, 1.65);
  const std::string statics =
      "  - {type: wall, from: [3.4, -6], to: [3.4, 6], height_m: 3}\n"
      "  - {type: table, at: [2.0, 1.0], length_m: 1.0, width_m: 0.6}\n"
      "  - {type: pillar, at: [3.0, 1.2], radius_m: 0.2}\n";
  const Scene full = make_scene(people, statics, std::string(kNoNoise) + "  ray_step: 1\n");
  const Scene stepped = make_scene(people, statics, std::string(kNoNoise) + "  ray_step: 4\n");
  const World world(full, 1, 10.0);
  XtionRenderer rf(world, full.xtion, kStartNs, 1);
  XtionRenderer rs(world, stepped.xtion, kStartNs, 1);
  RenderedDepthFrame ff;
  RenderedDepthFrame fs;
  rf.render(ff);
  rs.render(fs);
  EXPECT_EQ(ff.rays, 640u * 480u);
  EXPECT_LT(fs.rays, ff.rays / 4);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < ff.image.depth_mm.size(); ++i) {
    const int a = ff.image.depth_mm[i];
    const int b = fs.image.depth_mm[i];
    differ += ff.object_id[i] != fs.object_id[i] || std::abs(a - b) > 1;
  }
  EXPECT_LT(differ, ff.image.depth_mm.size() / 1000) << differ << " pixels differ";
}

TEST(XtionRendererTest, SameSeedGivesIdenticalFramesAndTimes) {
  const Scene scene = make_scene(person_yaml(kCameraX + 2.0, 0.2, 1.75),
                                 "  - {type: wall, from: [3.3, -6], to: [3.3, 6], height_m: 3}\n");
  const World world(scene, 3, 10.0);
  XtionRenderer a(world, scene.xtion, kStartNs, 11);
  XtionRenderer b(world, scene.xtion, kStartNs, 11);
  XtionRenderer c(world, scene.xtion, kStartNs, 12);
  RenderedDepthFrame fa;
  RenderedDepthFrame fb;
  RenderedDepthFrame fc;
  for (int n = 0; n < 3; ++n) {
    a.render(fa);
    b.render(fb);
    c.render(fc);
    EXPECT_EQ(fa.image.depth_mm, fb.image.depth_mm);
    EXPECT_EQ(fa.object_id, fb.object_id);
    EXPECT_EQ(fa.stamp_ns, fb.stamp_ns);
    EXPECT_EQ(fa.receive_ns, fb.receive_ns);
    EXPECT_EQ(fa.device_timestamp_us, fb.device_timestamp_us);
    EXPECT_NE(fa.image.depth_mm, fc.image.depth_mm);
  }
}

TEST(XtionRendererTest, FramesAreThirtyPerSecondWithTheDeviceClock) {
  const Scene scene = make_scene("", "", "  uptime_s: 100\n  transport_delay_ms: 25\n  transport_jitter_ms: 2\n");
  const World world(scene, 1, 10.0);
  XtionRenderer r(world, scene.xtion, kStartNs, 5);
  RenderedDepthFrame f;
  TimeNs first = 0;
  TimeNs last_receive = 0;
  for (std::uint64_t n = 0; n < 31; ++n) {
    r.render(f);
    EXPECT_EQ(f.index, n);
    EXPECT_EQ(f.image.sequence, n);
    EXPECT_EQ(f.image.stamp_ns, f.stamp_ns);
    if (n == 0) {
      first = f.stamp_ns;
      EXPECT_GE(first, kStartNs);
      EXPECT_LT(first, kStartNs + kNsPerS / 30);
    }
    EXPECT_EQ(f.stamp_ns, first + static_cast<TimeNs>(n) * kNsPerS / 30);
    EXPECT_EQ(f.device_timestamp_us,
              static_cast<std::uint64_t>(100'000'000 + (f.stamp_ns - kStartNs) / kNsPerUs));
    EXPECT_GE(f.receive_ns, f.stamp_ns + 25 * kNsPerMs);
    EXPECT_LT(f.receive_ns, f.stamp_ns + 40 * kNsPerMs);
    EXPECT_GT(f.receive_ns, last_receive);
    last_receive = f.receive_ns;
  }
  EXPECT_EQ(f.stamp_ns - first, kNsPerS);  // 30 frames a second
}

TEST(XtionTruthTest, PersonAtTwoMetresIsDetectableAndAtFiveIsNot) {
  const Scene scene = make_scene(person_yaml(kCameraX + 2.0, 0.4, 1.75) + person_yaml(kCameraX + 5.0, -0.6, 1.75));
  const World world(scene, 1, 10.0);
  XtionRenderer r(world, scene.xtion, kStartNs, 1);
  RenderedDepthFrame f;
  r.render(f);
  const auto truth = upper_body_truth(world, r, f);
  ASSERT_EQ(truth.size(), 2u);  // the far one too: its head is in the image
  const UpperBodyTruth& near = truth[0];
  EXPECT_EQ(near.person, world.people()[0].id);
  EXPECT_EQ(near.activity, Activity::kStanding);
  EXPECT_TRUE(near.head_in_image);
  EXPECT_TRUE(near.head_top_in_image);
  EXPECT_NEAR(near.depth_m, 2.0, 0.05);
  EXPECT_NEAR(near.head_top_robot.x(), kCameraX + 2.0, 0.05);
  EXPECT_NEAR(near.head_top_robot.y(), 0.4, 0.01);
  EXPECT_NEAR(near.head_top_robot.z(), 1.75, 0.01);  // the head top is the body height
  EXPECT_NEAR(near.head_top_optical.z(), 2.0, 0.05);
  EXPECT_NEAR(near.head_top_optical.x(), -0.4, 0.01);  // left of the camera is −x
  EXPECT_NEAR(near.head_top_optical.y(), 1.59 - 1.75, 0.01);  // above is −y
  EXPECT_GT(near.head_pixels, 1000u);
  EXPECT_GT(near.head_shoulders_pixels, 0.85 * near.head_shoulders_expected);
  EXPECT_TRUE(near.detectable);

  const UpperBodyTruth& far = truth[1];
  EXPECT_EQ(far.pixels, 0u);
  EXPECT_TRUE(far.head_in_image);
  EXPECT_NEAR(far.depth_m, 5.0, 0.05);
  EXPECT_FALSE(far.detectable);

  const std::string line = xtion_truth_line(f, truth);
  EXPECT_EQ(line.rfind("{\"xtion_frame\":0,\"stamp_ns\":" + std::to_string(f.stamp_ns), 0), 0u) << line;
  EXPECT_NE(line.find("\"person\":" + std::to_string(near.person) + ",\"state\":\"standing\""), std::string::npos);
  EXPECT_NE(line.find("\"detectable\":true"), std::string::npos);
  EXPECT_NE(line.find("\"detectable\":false"), std::string::npos);
  EXPECT_EQ(line.back(), '\n');
}

TEST(XtionTruthTest, PersonBehindAnotherIsOccluded) {
  // B (1.65 m) stands 1.2 m straight behind A (1.8 m): A hides B's head and shoulders.
  const Scene both = make_scene(person_yaml(kCameraX + 2.0, 0.0, 1.8) + person_yaml(kCameraX + 3.2, 0.0, 1.65));
  const Scene alone = make_scene(person_yaml(kCameraX + 3.2, 0.0, 1.65));
  const World world(both, 1, 10.0);
  const World world_alone(alone, 1, 10.0);
  XtionRenderer r(world, both.xtion, kStartNs, 1);
  XtionRenderer ra(world_alone, alone.xtion, kStartNs, 1);
  RenderedDepthFrame f;
  RenderedDepthFrame fa;
  r.render(f);
  ra.render(fa);
  const auto truth = upper_body_truth(world, r, f);
  const auto truth_alone = upper_body_truth(world_alone, ra, fa);
  ASSERT_EQ(truth.size(), 2u);
  ASSERT_EQ(truth_alone.size(), 1u);
  EXPECT_TRUE(truth[0].detectable);
  const UpperBodyTruth& hidden = truth[1];
  EXPECT_TRUE(hidden.head_in_image);  // in view, but behind A
  EXPECT_LT(hidden.head_shoulders_pixels, 0.3 * hidden.head_shoulders_expected);
  EXPECT_FALSE(hidden.detectable);
  // Alone, the same person is detectable, with the same expected count.
  EXPECT_TRUE(truth_alone[0].detectable);
  EXPECT_EQ(truth_alone[0].head_shoulders_expected, hidden.head_shoulders_expected);
  EXPECT_GT(truth_alone[0].head_shoulders_pixels, 3 * hidden.head_shoulders_pixels);
}

TEST(XtionTruthTest, DefaultMountSeesHeadAndShouldersFromNearToFar) {
  // The shortest and the tallest simulated bodies, their front 0.9 m and 3.25 m from the camera
  // (the torso's front is 0.11 m ahead of the body's centre).
  for (const double height : {1.5, 1.95}) {
    for (const double front : {0.9, 3.25}) {
      const Scene scene = make_scene(person_yaml(kCameraX + front + 0.11, 0.0, height));
      const World world(scene, 1, 10.0);
      XtionRenderer r(world, scene.xtion, kStartNs, 1);
      RenderedDepthFrame f;
      r.render(f);
      const auto truth = upper_body_truth(world, r, f);
      ASSERT_EQ(truth.size(), 1u);
      EXPECT_TRUE(truth[0].head_top_in_image) << height << " m at " << front << " m";
      EXPECT_TRUE(truth[0].detectable) << height << " m at " << front << " m: " << truth[0].head_shoulders_pixels
                                       << " of " << truth[0].head_shoulders_expected;
    }
  }
}

// Not a benchmark, a figure for the record: frames of a busy view (people walking across at
// 1–3.5 m, furniture, a wall just inside the range) and of the atrium's first seconds, on one core.
TEST(XtionRendererTest, RendersBusyViewsInReasonableTime) {
  std::string people;
  for (int i = 0; i < 6; ++i) {
    char buf[240];
    const double x = kCameraX + 1.2 + 0.4 * i;
    const double y = i % 2 == 0 ? -0.9 : 0.9;
    std::snprintf(buf, sizeof buf,
                  "  - start: [%.2f, %.2f]\n    speed_mps: 1.2\n    plan:\n      - walk: [[%.2f, %.2f]]\n", x, y, x, -y);
    people += buf;
  }
  const std::string statics =
      "  - {type: wall, from: [3.6, -6], to: [3.6, 6], height_m: 3}\n"
      "  - {type: table, at: [2.4, 1.2], length_m: 1.0, width_m: 0.6}\n"
      "  - {type: chair, at: [2.4, 0.5], yaw_deg: 90}\n"
      "  - {type: bench, at: [3.0, -1.3], yaw_deg: 90, length_m: 1.8}\n"
      "  - {type: pillar, at: [3.1, 1.6], radius_m: 0.25}\n"
      "  - {type: bin, at: [1.8, -1.0]}\n";
  const Scene busy = make_scene(people, statics);
  const Scene atrium = load_scene_file(kScenes + "atrium.yaml");
  const World busy_world(busy, 1, 60.0);
  const World atrium_world(atrium, 1, 60.0);
  for (const auto& [name, world] : {std::pair<const char*, const World*>{"busy", &busy_world},
                                    std::pair<const char*, const World*>{"atrium", &atrium_world}}) {
    for (const int step : {1, 4}) {
      XtionSpec spec = world->scene().xtion;
      spec.ray_step = step;
      XtionRenderer r(*world, spec, kStartNs, 1);
      RenderedDepthFrame f;
      r.render(f);  // the first frame allocates the buffers
      const int frames = step == 1 ? 3 : 30;
      std::size_t rays = 0;
      std::size_t data = 0;
      double worst_ms = 0.0;
      double total_ms = 0.0;
      for (int n = 0; n < frames; ++n) {
        const std::clock_t t0 = std::clock();  // CPU time: other processes on the machine do not count
        r.render(f);
        const double ms = 1e3 * static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
        total_ms += ms;
        worst_ms = std::max(worst_ms, ms);
        rays += f.rays;
        for (const std::uint16_t mm : f.image.depth_mm) data += mm != 0;
      }
      const std::clock_t t0 = std::clock();
      const auto truth = upper_body_truth(*world, r, f);
      const double truth_ms = 1e3 * static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
      std::printf("%s, ray_step %d: %.2f ms a frame (worst %.2f), %zu rays, %zu pixels with data; "
                  "truth of %zu people %.2f ms\n",
                  name, step, total_ms / frames, worst_ms, rays / static_cast<std::size_t>(frames),
                  data / static_cast<std::size_t>(frames), truth.size(), truth_ms);
      EXPECT_LE(rays / static_cast<std::size_t>(frames), 640u * 480u + 160u * 120u);
    }
  }
}

}  // namespace
}  // namespace motl::sim
