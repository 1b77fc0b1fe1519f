// The shipped leg model (config/legs/utm30lx.model) on simulated scans it was not trained on:
// 15 s of the atrium's Hokuyo rendered in memory with seed 9201 (training used 9001–9004, the
// README's held-out figures 9101; the 3D evaluation uses 1, 2, 5, 7, 11, 12). Floors a little
// below what the model scores, so a broken feature, segmentation, classifier or model file fails.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "labelled_revolutions.hpp"
#include "leg_evaluation.hpp"
#include "leg_scans.hpp"
#include "motl/core/leg_detector.hpp"
#include "motl/daemon/leg_model_file.hpp"

namespace motl::tools {
namespace {

const std::string kModel = std::string(MOTL_SOURCE_DIR) + "/config/legs/utm30lx.model";

TEST(LegDetectorSimTest, ShippedModelIsTheOriginalsForestAndSmall) {
  const auto forest = daemon::load_leg_model(kModel);
  EXPECT_EQ(forest->tree_count(), 100u);
  EXPECT_EQ(forest->data().depth, 8u);
  EXPECT_EQ(forest->data().min_samples_split, 20u);
  EXPECT_EQ(forest->data().features_per_split, 5u);
  EXPECT_GT(forest->data().positives, 10'000u);
  EXPECT_GT(forest->data().negatives, 10'000u);
  EXPECT_LT(std::filesystem::file_size(kModel), 1'000'000u);
}

TEST(LegDetectorSimTest, FindsPeopleInHeldOutScansAboveTheFloors) {
  const auto forest = daemon::load_leg_model(kModel);
  LegDetector detector(forest, LaserMount{});  // sensor frame, as the truth
  LegDetectorOptions pairs_only_options;
  pairs_only_options.lone_leg_people = false;
  LegDetector pairs_only(forest, LaserMount{}, pairs_only_options);
  auto source = render_hokuyo_scene(default_scene_path("atrium"), 9201, 15.0);
  LabelledScan scan;
  BinaryScore segments;
  PeopleScore people, pairs;
  std::size_t scans = 0;
  while (source->next(scan)) {
    ++scans;
    score_people(detector.detect(scan.scan), scan.legs, PeopleScoring{}, people);
    for (std::size_t k = 0; k < detector.segments().size(); ++k) {
      segments.add(is_leg_segment(scan.hits, detector.segments().data(k), detector.segments().count(k)),
                   detector.classified()[k].probability >= detector.options().leg_min_probability);
    }
    score_people(pairs_only.detect(scan.scan), scan.legs, PeopleScoring{}, pairs);
  }
  std::printf("%zu scans; segments: %llu, accuracy %.4f, precision %.4f, recall %.4f\n", scans,
              static_cast<unsigned long long>(segments.total()), segments.accuracy(), segments.precision(),
              segments.recall());
  std::printf("people: %llu in view; default: precision %.4f recall %.4f; pairs only: precision %.4f recall %.4f\n",
              static_cast<unsigned long long>(people.in_view), people.precision(), people.recall(), pairs.precision(),
              pairs.recall());
  ASSERT_EQ(scans, 600u);  // 40 Hz
  ASSERT_GT(people.in_view, 500u);  // the scene has people in view, so the floors mean something
  EXPECT_GE(segments.accuracy(), 0.96);
  EXPECT_GE(segments.precision(), 0.93);
  EXPECT_GE(segments.recall(), 0.97);
  EXPECT_GE(people.precision(), 0.93);
  EXPECT_GE(people.recall(), 0.85);
  EXPECT_GE(pairs.precision(), 0.97);
  EXPECT_GE(pairs.recall(), 0.45);
}

}  // namespace
}  // namespace motl::tools
