// The RGB-D upper-body detector: ROIs on the ground plane, template matching, the frame it hands
// on, the template builder and the template file. Depth images are painted by exact ray casting
// of simple bodies (ellipsoid head, cylinder neck, torso, arms and legs, boxes) over a floor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "motl/core/upper_body_detector.hpp"
#include "motl/core/upper_body_template.hpp"

namespace motl {
namespace {

// ---------------------------------------------------------------------------------------------
// The painter. World = robot frame: x forward, y left, z up, floor at z = 0.

struct Ellipsoid {
  Eigen::Vector3d centre, radii;
};
struct Block {  // axis-aligned box
  Eigen::Vector3d lo, hi;
};
struct Cylinder {  // vertical, elliptic cross-section
  Eigen::Vector2d centre;
  double rx, ry, z0, z1;
};
struct Scene {
  std::vector<Ellipsoid> ellipsoids;
  std::vector<Block> blocks;
  std::vector<Cylinder> cylinders;
};

constexpr double kNoHit = std::numeric_limits<double>::infinity();
constexpr double kHfov = 1.017, kVfov = 0.792;  // Xtion PRO LIVE
constexpr double kMaxRangeM = 8.0;              // beyond: no data

double smallest_root(double a, double b, double c) {
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0 || a <= 0.0) return kNoHit;
  const double s = std::sqrt(disc);
  const double t0 = (-b - s) / (2.0 * a), t1 = (-b + s) / (2.0 * a);
  if (t0 > 1e-9) return t0;
  return t1 > 1e-9 ? t1 : kNoHit;
}

double hit(const Ellipsoid& e, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d oo = (o - e.centre).cwiseQuotient(e.radii), dd = d.cwiseQuotient(e.radii);
  return smallest_root(dd.squaredNorm(), 2.0 * oo.dot(dd), oo.squaredNorm() - 1.0);
}

double hit(const Block& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0.0, t1 = kNoHit;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return kNoHit;
      continue;
    }
    double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 && t0 > 1e-9 ? t0 : kNoHit;
}

double hit(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector2d oo((o.x() - c.centre.x()) / c.rx, (o.y() - c.centre.y()) / c.ry);
  const Eigen::Vector2d dd(d.x() / c.rx, d.y() / c.ry);
  double best = kNoHit;
  const double t = smallest_root(dd.squaredNorm(), 2.0 * oo.dot(dd), oo.squaredNorm() - 1.0);
  if (t < kNoHit) {
    const double z = o.z() + t * d.z();
    if (z >= c.z0 && z <= c.z1) best = t;
  }
  for (const double zc : {c.z0, c.z1}) {  // caps
    if (std::abs(d.z()) < 1e-12) continue;
    const double tc = (zc - o.z()) / d.z();
    if (tc <= 1e-9 || tc >= best) continue;
    if ((oo + tc * dd).squaredNorm() <= 1.0) best = tc;
  }
  return best;
}

Eigen::Matrix3d robot_from_optical(const CameraMount& m) {
  Eigen::Matrix3d body_optical;
  body_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return (Eigen::AngleAxisd(m.yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(m.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(m.roll_rad, Eigen::Vector3d::UnitX()))
             .toRotationMatrix() *
         body_optical;
}

CameraMount level_mount(double height_m = 1.3) {
  CameraMount m;
  m.z_m = height_m;
  return m;
}

// The depth image of `scene` (plus the floor) from `mount`; the ray of pixel (u, v) is
// parametrised by its optical depth, so the hit parameter is the pixel's depth.
DepthImage render(const Scene& scene, const CameraMount& mount, int width = 640, int height = 480) {
  DepthImage image;
  image.stamp_ns = 1'767'268'800'000'000'000LL;
  image.sequence = 7;
  image.width = width;
  image.height = height;
  image.intrinsics = intrinsics_from_fov(width, height, kHfov, kVfov);
  image.depth_mm.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  const Eigen::Matrix3d r = robot_from_optical(mount);
  const Eigen::Vector3d o(mount.x_m, mount.y_m, mount.z_m);
  const CameraIntrinsics& k = image.intrinsics;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d d = r * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double t = d.z() < 0.0 ? -o.z() / d.z() : kNoHit;  // the floor
      for (const Ellipsoid& e : scene.ellipsoids) t = std::min(t, hit(e, o, d));
      for (const Block& b : scene.blocks) t = std::min(t, hit(b, o, d));
      for (const Cylinder& c : scene.cylinders) t = std::min(t, hit(c, o, d));
      if (t < kMaxRangeM) {
        image.depth_mm[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)] =
            static_cast<std::uint16_t>(std::lround(t * 1000.0));
      }
    }
  }
  return image;
}

// A standing adult facing the camera, `height_m` tall (0.5 m across the arms at 1.75 m), centred
// on `at` (robot frame).
void add_person(Scene& s, const Eigen::Vector2d& at, double height_m = 1.75) {
  const double k = height_m / 1.75;
  const double x = at.x(), y = at.y();
  s.ellipsoids.push_back({{x, y, height_m - 0.115 * k}, {0.1 * k, 0.085 * k, 0.115 * k}});
  s.cylinders.push_back({{x, y}, 0.055 * k, 0.055 * k, height_m - 0.27 * k, height_m - 0.2 * k});  // neck
  s.cylinders.push_back({{x, y}, 0.12 * k, 0.17 * k, 0.85 * k, height_m - 0.27 * k});             // torso
  for (const double side : {-1.0, 1.0}) {
    s.cylinders.push_back({{x, y + side * 0.215 * k}, 0.04 * k, 0.04 * k, 0.8 * k, height_m - 0.3 * k});  // arm
    s.cylinders.push_back({{x, y + side * 0.1 * k}, 0.07 * k, 0.07 * k, 0.0, 0.85 * k});                  // leg
  }
}

// An adult sitting on a stool, facing the camera (thighs towards it), the top of the head at
// 1.25 m; `at` is the torso's centre.
void add_sitting_person(Scene& s, const Eigen::Vector2d& at) {
  const double x = at.x(), y = at.y();
  s.ellipsoids.push_back({{x, y, 1.25 - 0.115}, {0.1, 0.085, 0.115}});
  s.cylinders.push_back({{x, y}, 0.055, 0.055, 0.98, 1.05});  // neck
  s.cylinders.push_back({{x, y}, 0.12, 0.17, 0.5, 0.98});     // torso
  s.blocks.push_back({{x - 0.45, y - 0.18, 0.42}, {x, y + 0.18, 0.56}});  // thighs
  s.blocks.push_back({{x - 0.15, y - 0.2, 0.0}, {x + 0.2, y + 0.2, 0.42}});  // stool
  for (const double side : {-1.0, 1.0}) {
    s.cylinders.push_back({{x, y + side * 0.215}, 0.04, 0.04, 0.55, 0.95});  // arm
    s.cylinders.push_back({{x - 0.4, y + side * 0.1}, 0.06, 0.06, 0.0, 0.45});  // lower leg
  }
}

void add_block(Scene& s, const Eigen::Vector2d& centre, double depth_m, double width_m, double height_m) {
  s.blocks.push_back({{centre.x() - depth_m / 2, centre.y() - width_m / 2, 0.0},
                      {centre.x() + depth_m / 2, centre.y() + width_m / 2, height_m}});
}

Scene person_at(const Eigen::Vector2d& at) {
  Scene s;
  add_person(s, at);
  return s;
}

std::shared_ptr<const UpperBodyTemplate> drawn_template() {
  return std::make_shared<const UpperBodyTemplate>(test_only::analytic_upper_body_template());
}

// The detection nearest `at`, or null.
const Detection* nearest(const DetectionFrame& f, const Eigen::Vector2d& at) {
  const Detection* best = nullptr;
  for (const Detection& d : f.detections) {
    if (best == nullptr || (d.position_m - at).norm() < (best->position_m - at).norm()) best = &d;
  }
  return best;
}

double best_score(const UpperBodyDetector& detector) {
  double best = kNoHit;
  for (const UpperBodyCandidate& c : detector.candidates()) best = std::min(best, c.score);
  return best;
}

// ---------------------------------------------------------------------------------------------

TEST(UpperBodyDetectorTest, DetectsAStandingPersonAtItsPositionFromOneAndAHalfToThreeMetres) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  for (const double range : {1.5, 2.5, 3.3}) {
    SCOPED_TRACE(range);
    const Eigen::Vector2d at(range, 0.0);
    const DepthImage image = render(person_at(at), level_mount());
    const DetectionFrame frame = detector.detect(image);
    ASSERT_EQ(frame.detections.size(), 1u);
    const Detection& d = frame.detections[0];
    EXPECT_LT((d.position_m - at).norm(), 0.15) << d.position_m.transpose();
    EXPECT_GT(d.probability, 0.0);
    EXPECT_LE(d.probability, 1.0);
  }
}

TEST(UpperBodyDetectorTest, DetectsAPersonOffTheOpticalAxis) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  const Eigen::Vector2d at(2.8, 0.9);
  const DetectionFrame frame = detector.detect(render(person_at(at), level_mount()));
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15) << frame.detections[0].position_m.transpose();
}

TEST(UpperBodyDetectorTest, HandsOnAFrameOfTheImagesStampWithTheRoisBox) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  const Eigen::Vector2d at(2.5, -0.3);
  const DepthImage image = render(person_at(at), level_mount());
  const DetectionFrame frame = detector.detect(image);
  EXPECT_EQ(frame.detector, DetectorId::kUpperBodyRgbd);
  EXPECT_EQ(frame.stamp_ns, image.stamp_ns);
  ASSERT_EQ(frame.detections.size(), 1u);
  const Detection& d = frame.detections[0];
  EXPECT_EQ(d.detector, DetectorId::kUpperBodyRgbd);
  EXPECT_EQ(d.stamp_ns, image.stamp_ns);
  EXPECT_EQ(d.cluster_id, 0u);
  EXPECT_EQ(d.features, nullptr);
  // The box: the person's visible front from the lowest visible point to the top of the head.
  EXPECT_NEAR(d.box.max_m.z(), 1.75, 0.02);
  EXPECT_LT(d.box.min_m.z(), 0.35);  // the image's bottom edge cuts the legs at ≈0.3 m
  EXPECT_NEAR(0.5 * (d.box.min_m.y() + d.box.max_m.y()), at.y(), 0.05);
  EXPECT_GT(d.box.min_m.x(), at.x() - 0.2);
  EXPECT_LT(d.box.max_m.x(), at.x() + 0.2);
  // The intermediate results: one accepted ROI with the person's height, one kept candidate.
  int accepted = 0;
  for (const UpperBodyRoi& roi : detector.rois()) {
    if (roi.status != UpperBodyRoiStatus::kAccepted) continue;
    ++accepted;
    EXPECT_NEAR(roi.top_height_m, 1.75, 0.02);
    EXPECT_NEAR(roi.near_m, at.x() - 0.12, 0.05);
    EXPECT_GT(roi.region.height_px, 0.0);
  }
  EXPECT_EQ(accepted, 1);
  int kept = 0;
  for (const UpperBodyCandidate& c : detector.candidates()) {
    if (c.detection < 0) continue;
    ++kept;
    EXPECT_LT(c.score, 0.25);
    EXPECT_DOUBLE_EQ(c.probability, d.probability);
  }
  EXPECT_EQ(kept, 1);
}

TEST(UpperBodyDetectorTest, SeesNothingOnAnEmptyFloor) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  const DetectionFrame frame = detector.detect(render(Scene{}, level_mount()));
  EXPECT_TRUE(frame.detections.empty());
  EXPECT_TRUE(detector.rois().empty());
  EXPECT_TRUE(detector.candidates().empty());
}

TEST(UpperBodyDetectorTest, RejectsACabinetThatScoresWorseThanAPerson) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene cabinet;
  add_block(cabinet, {2.5, 0.0}, 0.4, 0.6, 1.6);
  const DetectionFrame frame = detector.detect(render(cabinet, level_mount()));
  EXPECT_TRUE(frame.detections.empty());
  // Its ROI passes the height test: only the template tells it from a person.
  ASSERT_FALSE(detector.rois().empty());
  EXPECT_EQ(detector.rois()[0].status, UpperBodyRoiStatus::kAccepted);
  const double cabinet_score = best_score(detector);
  detector.detect(render(person_at({2.5, 0.0}), level_mount()));
  EXPECT_LT(best_score(detector), cabinet_score);
}

TEST(UpperBodyDetectorTest, RejectsAWallTallerThanAPerson) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene wall;
  add_block(wall, {3.0, 0.0}, 0.1, 4.0, 2.8);
  EXPECT_TRUE(detector.detect(render(wall, level_mount())).detections.empty());
  ASSERT_EQ(detector.rois().size(), 1u);
  EXPECT_EQ(detector.rois()[0].status, UpperBodyRoiStatus::kTooHigh);  // points counted up to 2.5 m
  EXPECT_TRUE(detector.candidates().empty());
}

TEST(UpperBodyDetectorTest, TwoPeopleAMetreApartGiveTwoDetections) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene s;
  add_person(s, {2.5, 0.5});
  add_person(s, {2.5, -0.5});
  const DetectionFrame frame = detector.detect(render(s, level_mount()));
  ASSERT_EQ(frame.detections.size(), 2u);
  for (const Eigen::Vector2d& at : {Eigen::Vector2d(2.5, 0.5), Eigen::Vector2d(2.5, -0.5)}) {
    const Detection* d = nearest(frame, at);
    ASSERT_NE(d, nullptr);
    EXPECT_LT((d->position_m - at).norm(), 0.15) << d->position_m.transpose();
  }
}

TEST(UpperBodyDetectorTest, DetectsAPersonWhoseLowerHalfIsHiddenBehindABox) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene s;
  const Eigen::Vector2d at(3.0, 0.0);
  add_person(s, at);
  add_block(s, {1.8, 0.0}, 0.4, 1.0, 1.0);  // hides the person below about 0.9 m
  const DetectionFrame frame = detector.detect(render(s, level_mount()));
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15);
}

TEST(UpperBodyDetectorTest, DetectsAPersonHalfHiddenSidewaysBelowTheShoulders) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene s;
  const Eigen::Vector2d at(3.0, 0.0);
  add_person(s, at);
  s.blocks.push_back({{2.3, -1.0, 0.0}, {2.5, 0.0, 1.3}});  // its edge on the line of sight to the person's middle
  const DetectionFrame frame = detector.detect(render(s, level_mount()));
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15);
}

// A known limitation, as in the reference: with half the head and one shoulder hidden, the
// template distance exceeds the threshold (≈0.26 against 0.25).
TEST(UpperBodyDetectorTest, MissesAPersonHalfHiddenSidewaysUpToTheHead) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene s;
  add_person(s, {3.0, 0.0});
  s.blocks.push_back({{2.3, -1.0, 0.0}, {2.5, 0.0, 1.9}});
  EXPECT_TRUE(detector.detect(render(s, level_mount())).detections.empty());
  double person = kNoHit;
  for (const UpperBodyCandidate& c : detector.candidates()) {
    if (c.robot_m.x() > 2.7) person = std::min(person, c.score);
  }
  EXPECT_GE(person, 0.25);
  EXPECT_LT(person, 0.35);
}

TEST(UpperBodyDetectorTest, DetectsASittingPerson) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  Scene s;
  const Eigen::Vector2d at(2.5, 0.0);
  add_sitting_person(s, at);
  const DetectionFrame frame = detector.detect(render(s, level_mount()));
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15) << frame.detections[0].position_m.transpose();
}

TEST(UpperBodyDetectorTest, DetectsAPersonWithTheCameraTiltedDown) {
  CameraMount mount = level_mount(1.3);
  mount.pitch_rad = 0.15;
  mount.x_m = 0.2;
  mount.y_m = -0.1;
  UpperBodyDetector detector(drawn_template(), mount);
  const Eigen::Vector2d at(2.7, 0.3);
  const DetectionFrame frame = detector.detect(render(person_at(at), mount));
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15) << frame.detections[0].position_m.transpose();
  ASSERT_FALSE(detector.rois().empty());
  EXPECT_NEAR(detector.rois()[0].top_height_m, 1.75, 0.03);
}

TEST(UpperBodyDetectorTest, ConfidenceFallsWithRange) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  double previous = 2.0;
  for (const double range : {2.5, 4.5, 5.5}) {
    SCOPED_TRACE(range);
    const DetectionFrame frame = detector.detect(render(person_at({range, 0.0}), level_mount()));
    ASSERT_EQ(frame.detections.size(), 1u);
    EXPECT_LT(frame.detections[0].probability, previous);
    previous = frame.detections[0].probability;
  }
}

TEST(UpperBodyDetectorTest, WorksOnQuarterResolutionImages) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  for (const double range : {1.5, 2.5, 4.0}) {
    SCOPED_TRACE(range);
    const Eigen::Vector2d at(range, 0.2);
    const DetectionFrame frame = detector.detect(render(person_at(at), level_mount(), 320, 240));
    ASSERT_EQ(frame.detections.size(), 1u);
    EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15);
  }
  // The threshold follows the focal lengths: a quarter of the pixels, a quarter of the threshold.
  EXPECT_NEAR(detector.roi_finder().threshold_used(),
              500.0 * intrinsics_from_fov(320, 240, kHfov, kVfov).fx * intrinsics_from_fov(320, 240, kHfov, kVfov).fy /
                  (525.0 * 525.0),
              1e-6);
}

TEST(UpperBodyDetectorTest, DegenerateImagesGiveAnEmptyFrameOrInvalidArgument) {
  UpperBodyDetector detector(drawn_template(), level_mount());
  DepthImage zeros;
  zeros.width = 640;
  zeros.height = 480;
  zeros.intrinsics = intrinsics_from_fov(640, 480, kHfov, kVfov);
  zeros.depth_mm.assign(640 * 480, 0);
  EXPECT_TRUE(detector.detect(zeros).detections.empty());

  DepthImage empty = zeros;
  empty.width = 0;
  empty.depth_mm.clear();
  EXPECT_TRUE(detector.detect(empty).detections.empty());

  DepthImage one_pixel = zeros;
  one_pixel.width = one_pixel.height = 1;
  one_pixel.depth_mm.assign(1, 2000);
  EXPECT_TRUE(detector.detect(one_pixel).detections.empty());

  DepthImage mismatch = zeros;
  mismatch.depth_mm.resize(640 * 479);
  EXPECT_THROW(detector.detect(mismatch), std::invalid_argument);

  DepthImage zero_width = zeros;
  zero_width.width = 0;  // but still 640·480 values
  EXPECT_THROW(detector.detect(zero_width), std::invalid_argument);

  DepthImage negative = zeros;
  negative.width = -640;
  negative.height = -480;
  EXPECT_THROW(detector.detect(negative), std::invalid_argument);

  DepthImage no_focal = zeros;
  no_focal.intrinsics.fx = 0.0;
  EXPECT_THROW(detector.detect(no_focal), std::invalid_argument);
  no_focal.intrinsics.fx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(detector.detect(no_focal), std::invalid_argument);

  // Every pixel at the same depth (a wall filling the view), then the maximum depth value.
  DepthImage wall = zeros;
  wall.depth_mm.assign(640 * 480, 1500);
  EXPECT_TRUE(detector.detect(wall).detections.empty());
  wall.depth_mm.assign(640 * 480, 0xFFFF);
  EXPECT_TRUE(detector.detect(wall).detections.empty());

  // Still works afterwards.
  EXPECT_EQ(detector.detect(render(person_at({2.5, 0.0}), level_mount())).detections.size(), 1u);
}

TEST(UpperBodyDetectorTest, RefusesBadTemplatesAndOptions) {
  EXPECT_THROW(UpperBodyDetector(nullptr, level_mount()), std::invalid_argument);
  auto empty = std::make_shared<UpperBodyTemplate>();
  EXPECT_THROW(UpperBodyDetector(empty, level_mount()), std::invalid_argument);
  auto blank = std::make_shared<UpperBodyTemplate>(test_only::analytic_upper_body_template());
  std::fill(blank->values.begin(), blank->values.end(), 0.0f);
  EXPECT_THROW(UpperBodyDetector(blank, level_mount()), std::invalid_argument);

  auto with = [](auto change) {
    UpperBodyDetectorOptions o;
    change(o);
    return UpperBodyDetector(drawn_template(), level_mount(), o);
  };
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.evaluation_stride_px = 0; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.evaluation_nr_scales = 0; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.evaluation_scale_stride = 0.9; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.greedy_nms_overlap_threshold = 0.0; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.evaluation_nms_threshold_lm = -1.0; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.rois.bins_per_m_x = 0.0; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.rois.max_x_m = -4.0; }), std::invalid_argument);
  EXPECT_THROW(with([](UpperBodyDetectorOptions& o) { o.rois.bins_per_m_z = 1e6; }), std::invalid_argument);
  CameraMount bad = level_mount();
  bad.pitch_rad = std::numeric_limits<double>::infinity();
  EXPECT_THROW(UpperBodyDetector(drawn_template(), bad), std::invalid_argument);
}

TEST(UpperBodyDetectorTest, TheGroundPlaneGivesHeightsAboveTheFloor) {
  CameraMount mount = level_mount(1.3);
  mount.pitch_rad = 0.3;
  mount.yaw_rad = 0.5;
  const CameraGround ground(mount);
  const Eigen::Matrix3d r = robot_from_optical(mount);
  const Eigen::Vector3d p(0.4, -0.2, 3.0);  // optical
  const Eigen::Vector3d robot = r * p + Eigen::Vector3d(0, 0, 1.3);
  EXPECT_NEAR(ground.height_m(p), robot.z(), 1e-12);
  EXPECT_NEAR((ground.robot_from_optical(p) - robot).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ground.optical_from_ground(ground.ground_from_optical(p)) - p).norm(), 0.0, 1e-12);
  const Eigen::Vector3d g = ground.ground_from_optical(p);
  EXPECT_NEAR(g.y(), robot.z(), 1e-12);
  EXPECT_NEAR(std::hypot(g.x(), g.z()), robot.head<2>().norm(), 1e-12);  // camera at the origin
  EXPECT_NEAR(ground.normal().dot(p) + ground.offset_m(), robot.z(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The template and its file.

TEST(UpperBodyTemplateTest, TheFileRoundTrips) {
  UpperBodyTemplate t = test_only::analytic_upper_body_template();
  t.values[100] = 1.07f;
  t.example_count = 42;
  const std::vector<std::uint8_t> bytes = encode_upper_body_template(t);
  EXPECT_EQ(bytes.size(), kUpperBodyTemplateHeaderBytes + 4u * 30u * 30u);
  const UpperBodyTemplate back = decode_upper_body_template(bytes);
  EXPECT_EQ(back.size, t.size);
  EXPECT_EQ(back.values, t.values);
  EXPECT_EQ(back.example_count, 42u);
}

TEST(UpperBodyTemplateTest, TheFileRefusesEveryTruncationAndEveryFlippedByte) {
  const std::vector<std::uint8_t> bytes = encode_upper_body_template(test_only::analytic_upper_body_template(12));
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW(decode_upper_body_template(cut), UpperBodyTemplateFormatError) << n;
  }
  std::vector<std::uint8_t> padded = bytes;
  padded.push_back(0);
  EXPECT_THROW(decode_upper_body_template(padded), UpperBodyTemplateFormatError);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::vector<std::uint8_t> flipped = bytes;
    flipped[i] ^= 0x5A;
    EXPECT_THROW(decode_upper_body_template(flipped), UpperBodyTemplateFormatError) << i;
  }
}

TEST(UpperBodyTemplateTest, TheFileRefusesValuesThatAreNotATemplate) {
  UpperBodyTemplate t = test_only::analytic_upper_body_template(8);
  t.values[3] = -1.0f;
  EXPECT_THROW(encode_upper_body_template(t), std::invalid_argument);
  t.values.pop_back();
  EXPECT_THROW(encode_upper_body_template(t), std::invalid_argument);
}

// Labelled examples painted at several ranges and offsets, each with the region the detector's
// ROI step gives for it: the crops the builder averages are the detector's own. Painted once.
const std::vector<TemplateExample>& painted_examples() {
  static const std::vector<TemplateExample> examples = [] {
    std::vector<TemplateExample> out;
    UpperBodyDetector detector(drawn_template(), level_mount());
    for (const Eigen::Vector2d& at : {Eigen::Vector2d(1.6, 0.0), Eigen::Vector2d(2.2, 0.4), Eigen::Vector2d(2.9, -0.5),
                                     Eigen::Vector2d(3.6, 0.2), Eigen::Vector2d(4.5, -0.3)}) {
      for (const double height : {1.65, 1.75, 1.85}) {
        Scene s;
        add_person(s, at, height);
        TemplateExample e;
        e.image = render(s, level_mount());
        detector.detect(e.image);
        for (const UpperBodyRoi& roi : detector.rois()) {
          if (roi.status == UpperBodyRoiStatus::kAccepted) e.region = roi.region;
        }
        out.push_back(e);
      }
    }
    return out;
  }();
  return examples;
}

TEST(UpperBodyTemplateTest, BuiltFromPaintedPeopleItIsAHeadAndShoulders) {
  const UpperBodyTemplate t = build_upper_body_template(painted_examples(), 30);
  ASSERT_EQ(t.size, 30);
  EXPECT_EQ(t.example_count, 15u);
  // Centre on, near 1 (normalised depth); the four corners off.
  EXPECT_NEAR(t.at(15, 15), 1.0f, 0.05f);
  EXPECT_EQ(t.at(0, 0), 0.0f);
  EXPECT_EQ(t.at(29, 0), 0.0f);
  EXPECT_EQ(t.at(0, 29), 0.0f);
  EXPECT_EQ(t.at(29, 29), 0.0f);
  // Head: the top rows are off, the head's middle column is on below them; beside the head off.
  EXPECT_EQ(t.at(15, 0), 0.0f);
  EXPECT_GT(t.at(15, 6), 0.0f);
  EXPECT_EQ(t.at(5, 8), 0.0f);
  EXPECT_EQ(t.at(24, 8), 0.0f);
  // Shoulders: the bottom rows are on much wider than the head.
  int head_width = 0, shoulder_width = 0;
  for (int i = 0; i < 30; ++i) {
    head_width += t.at(i, 8) > 0.0f ? 1 : 0;
    shoulder_width += t.at(i, 26) > 0.0f ? 1 : 0;
  }
  EXPECT_GE(head_width, 5);
  EXPECT_LE(head_width, 12);
  EXPECT_GE(shoulder_width, 2 * head_width);
  EXPECT_LT(shoulder_width, 30);
}

TEST(UpperBodyTemplateTest, ABuiltTemplateDetectsPeopleAndNotACabinet) {
  auto built = std::make_shared<const UpperBodyTemplate>(build_upper_body_template(painted_examples(), 30));
  UpperBodyDetector detector(built, level_mount());
  const Eigen::Vector2d at(3.1, 0.3);
  const DetectionFrame frame = detector.detect(render(person_at(at), level_mount()));
  ASSERT_EQ(frame.detections.size(), 1u);
  EXPECT_LT((frame.detections[0].position_m - at).norm(), 0.15);
  Scene cabinet;
  add_block(cabinet, {2.5, 0.0}, 0.4, 0.6, 1.6);
  EXPECT_TRUE(detector.detect(render(cabinet, level_mount())).detections.empty());
}

TEST(UpperBodyTemplateTest, TheAccumulatorBuildsTheSameTemplateOneExampleAtATime) {
  const std::vector<TemplateExample>& examples = painted_examples();
  UpperBodyTemplateAccumulator accumulator(30);
  EXPECT_THROW(accumulator.build(), std::invalid_argument);
  for (const TemplateExample& e : examples) EXPECT_TRUE(accumulator.add(e.image, e.region));
  EXPECT_FALSE(accumulator.add(examples[0].image, UpperBodyRegion{}));  // no extent
  EXPECT_EQ(accumulator.used(), examples.size());
  EXPECT_EQ(accumulator.skipped(), 1u);
  EXPECT_EQ(accumulator.build().values, build_upper_body_template(examples, 30).values);
}

TEST(UpperBodyTemplateTest, TheBuilderRefusesNoUsableExample) {
  EXPECT_THROW(build_upper_body_template({}, 30), std::invalid_argument);
  std::vector<TemplateExample> nothing(1);
  nothing[0].image = render(Scene{}, level_mount());
  EXPECT_THROW(build_upper_body_template(nothing, 30), std::invalid_argument);
  EXPECT_THROW(build_upper_body_template(painted_examples(), 2), std::invalid_argument);
}

}  // namespace
}  // namespace motl
