// The RGB-D upper-body detector with the shipped template on frames the simulated Xtion renders:
// people at known places (distance, a person half hidden, a sitter, furniture alone), and
// precision and recall floors on held-out frames of a scene and seeds neither the template
// (config/upper_body/README.md) nor the evaluation uses.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "depth_frames.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "motl/daemon/leg_model_file.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/world.hpp"
#include "motl/sim/xtion_renderer.hpp"
#include "upper_body_evaluation.hpp"

namespace motl::tools {
namespace {

constexpr TimeNs kStartNs = 1767268800LL * kNsPerS;

std::shared_ptr<const UpperBodyTemplate> shipped() {
  static const auto t = daemon::load_upper_body_template("");
  return t;
}

// One frame of a scene given as YAML (the robot at the origin facing +x, the default mount),
// one second in so that the people stand where they were put.
DepthImage render(const std::string& body_yaml, sim::XtionSpec* spec_out = nullptr) {
  const sim::Scene scene =
      sim::parse_scene("name: t\n" + body_yaml + "robot:\n  path: [[0, 0]]\nxtion:\n  enabled: true\n", "t.yaml");
  const sim::World world(scene, 3, 10.0);
  sim::XtionRenderer renderer(world, scene.xtion, kStartNs, 3);
  sim::RenderedDepthFrame frame;
  for (int i = 0; i < 30; ++i) renderer.render(frame);
  if (spec_out) *spec_out = scene.xtion;
  return frame.image;
}

std::string standing(double x, double y, double height_m = 1.75) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "  - start: [%.2f, %.2f]\n    body: {height_m: %.2f}\n    plan:\n      - stand: 60\n", x,
                y, height_m);
  return buf;
}

DetectionFrame detect(const std::string& yaml) {
  sim::XtionSpec spec;
  const DepthImage image = render(yaml, &spec);
  UpperBodyDetector detector(shipped(), camera_mount(spec));
  return detector.detect(image);
}

bool found_near(const DetectionFrame& f, double x, double y, double gate_m = 0.3) {
  for (const Detection& d : f.detections) {
    if (std::hypot(d.position_m.x() - x, d.position_m.y() - y) < gate_m) return true;
  }
  return false;
}

TEST(UpperBodySimTest, FindsAStandingPersonFromOneToThreeAndAHalfMetres) {
  for (const double x : {1.3, 2.0, 2.8, 3.4}) {
    const DetectionFrame f = detect("people:\n" + standing(x, 0.0));
    EXPECT_EQ(f.detections.size(), 1u) << "at " << x << " m";
    EXPECT_TRUE(found_near(f, x, 0.0)) << "at " << x << " m";
  }
}

TEST(UpperBodySimTest, FindsShortAndTallPeopleAndTwoSideBySide) {
  EXPECT_TRUE(found_near(detect("people:\n" + standing(2.2, 0.3, 1.55)), 2.2, 0.3));
  EXPECT_TRUE(found_near(detect("people:\n" + standing(2.6, -0.3, 1.95)), 2.6, -0.3));
  const DetectionFrame two = detect("people:\n" + standing(2.5, 0.5) + standing(2.5, -0.5));
  EXPECT_TRUE(found_near(two, 2.5, 0.5));
  EXPECT_TRUE(found_near(two, 2.5, -0.5));
}

TEST(UpperBodySimTest, FindsAPersonWhoseLowerBodyIsHiddenBehindATable) {
  const std::string table = "statics:\n  - {type: box, at: [1.9, 0], length_m: 0.6, width_m: 1.2, height_m: 0.9, class: furniture}\n";
  EXPECT_TRUE(found_near(detect(table + "people:\n" + standing(2.4, 0.0)), 2.4, 0.0));
}

TEST(UpperBodySimTest, FindsASittingPerson) {
  const std::string bench =
      "statics:\n  - {type: chair, name: c1, at: [2.3, 0], yaw_deg: 180}\n"
      "people:\n  - start: [2.3, 0.6]\n    plan:\n      - sit: c1\n        for_s: 60\n";
  const DetectionFrame f = detect(bench);
  EXPECT_TRUE(found_near(f, 2.3, 0.0, 0.4)) << f.detections.size() << " detections";
}

TEST(UpperBodySimTest, SeesNoPersonInFurnitureAlone) {
  const std::string furniture =
      "statics:\n"
      "  - {type: box, at: [2.5, 0.8], length_m: 0.6, width_m: 0.6, height_m: 1.6, class: furniture}\n"
      "  - {type: pillar, at: [3.0, -0.8], radius_m: 0.25, height_m: 4}\n"
      "  - {type: table, at: [2.0, 0], length_m: 1.2, width_m: 0.8}\n";
  EXPECT_TRUE(detect(furniture).detections.empty());
}

// Held out: the hall (the template was built in the corridor), a seed no other test or the
// evaluation uses; the floors sit below what it measured (README "RGB-D upper-body detector").
TEST(UpperBodySimTest, HeldOutFramesKeepPrecisionAndRecallFloors) {
  const std::string scene = std::string(MOTL_SOURCE_DIR) + "/config/scenes/hall.yaml";
  std::unique_ptr<LabelledDepthSource> source = render_xtion_scene(scene, 9402, 30.0, 3);
  UpperBodyDetector detector(shipped(), camera_mount(source->spec()));
  UpperBodyScore score;
  LabelledDepthFrame frame;
  while (source->next(frame)) score_upper_bodies(detector.detect(frame.image), frame.people, {}, score);
  std::printf("%s", upper_body_score_table(score).c_str());
  ASSERT_GT(score.all.detectable, 100u);
  EXPECT_GT(score.all.precision(), 0.9);
  EXPECT_GT(score.all.recall(), 0.6);
}

}  // namespace
}  // namespace motl::tools
