// The evaluation's own arithmetic (README "Evaluation"): posture and group from truth.jsonl, the
// strict and surviving boxes of a person, the perfect classifier's AP and the recall breakdowns.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cluster_truth.hpp"
#include "evaluation.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/world.hpp"
#include "person_truth.hpp"

namespace motl::tools {
namespace {

TEST(PersonTruthTest, ReadsPostureAndGroupOfTheNearestRevolution) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "motl_person_truth";
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "truth.jsonl");
    const char* box = R"("world_box":{"center":[0,0,0.9],"size":[0.3,0.5,1.8],"yaw_rad":0},"points":12)";
    out << R"({"revolution":0,"start_stamp_ns":0,"end_stamp_ns":100,"box_stamp_ns":50,"robot":{},"people":[)"
        << R"({"id":7,"class":"person","state":"walking","group":3,)" << box << "},"
        << R"({"id":9,"class":"person","state":"sitting",)" << box << R"(}],"movers":[]})" << "\n";
    out << R"({"hokuyo_scan":0,"stamp_ns":60,"legs":[]})" << "\n";
    out << R"({"revolution":1,"start_stamp_ns":101,"end_stamp_ns":200,"box_stamp_ns":150,"robot":{},"people":[)"
        << R"({"id":7,"class":"person","state":"standing","group":3,)" << box << R"(}],"movers":[)"
        << R"({"id":2,"class":"trolley",)" << box << "}]}\n";
  }
  const PersonTruth truth = PersonTruth::read(dir.string());
  EXPECT_EQ(truth.revolutions(), 2u);
  PersonState s;
  ASSERT_TRUE(truth.find(40, 7, s));
  EXPECT_EQ(s.activity, sim::Activity::kWalking);
  EXPECT_TRUE(s.in_group);
  ASSERT_TRUE(truth.find(60, 9, s));
  EXPECT_EQ(s.activity, sim::Activity::kSitting);
  EXPECT_FALSE(s.in_group);
  ASSERT_TRUE(truth.find(140, 7, s));
  EXPECT_EQ(s.activity, sim::Activity::kStanding);
  EXPECT_FALSE(truth.find(140, 9, s));  // not listed in revolution 1
  EXPECT_FALSE(truth.find(140, 2, s));  // a mover, not a person
  EXPECT_EQ(PersonTruth::read((dir / "none").string()).revolutions(), 0u);
}

// A person as a column of points 3 m ahead of a sensor 0.8 m above the floor, from the floor
// (sensor z -0.8) to 1.7 m: the height filter removes the lowest 0.2 m.
LabelledRevolution column_of_points() {
  LabelledRevolution r;
  for (int i = 0; i <= 17; ++i) {
    for (const float dy : {-0.2f, 0.2f}) {
      for (const float dx : {0.0f, 0.25f}) {
        LidarPoint p;
        p.x_m = 3.0f + dx;
        p.y_m = dy;
        p.z_m = -0.8f + 0.1f * static_cast<float>(i);
        r.revolution.points.push_back(p);
        r.object_id.push_back(40);
        r.object_class.push_back(sim::ObjectClass::kPerson);
      }
    }
  }
  return r;
}

TEST(ClusterTruthTest, SurvivingBoxIsThatOfThePointsTheHeightFilterKeeps) {
  const LabelledRevolution r = column_of_points();
  FilteredCloud filtered;
  HeightFilterOptions paper;  // no low band: the paper's clustering
  paper.low_band_m = 0.0f;
  filter_height(r.revolution, paper, filtered);
  const std::vector<VisiblePerson> people = visible_people(r, filtered, VolumeFilterOptions{});
  ASSERT_EQ(people.size(), 1u);
  EXPECT_EQ(people[0].points, 72u);
  EXPECT_EQ(people[0].surviving_points, filtered.size());
  EXPECT_LT(people[0].surviving_points, people[0].points);
  EXPECT_NEAR(people[0].box.min_m.z(), -0.8f, 1e-5f);
  EXPECT_GE(people[0].surviving_box.min_m.z(), -0.6f - 1e-5f);
  EXPECT_TRUE(people[0].surviving_human_sized);  // 0.25 x 0.4 x 1.5 m
  // A perfect cluster of the surviving points: IoU 1 with the surviving box, less with the strict one.
  const ClusterTruth t = cluster_truth(r, filtered.index, people);
  EXPECT_EQ(t.best_person_surviving, 40u);
  EXPECT_NEAR(t.best_iou_surviving, 1.0, 1e-6);
  EXPECT_LT(t.best_iou, 0.95);
  // Without the filtered cloud the surviving fields stay empty.
  EXPECT_EQ(visible_people(r)[0].surviving_points, 0u);
  // With the low band (the separated segmentation gives it back to the clusters) the surviving
  // box reaches down to it: the returns at 0.1 m, not those at 0 (the floor's height).
  FilteredCloud with_low;
  filter_height(r.revolution, HeightFilterOptions{}, with_low);
  // The rows at 0.1 m and at 0.2 m, which is just under the cut in float.
  ASSERT_EQ(with_low.size() + with_low.low_index.size(), filtered.size() + 8u);
  const std::vector<VisiblePerson> low = visible_people(r, with_low, VolumeFilterOptions{});
  EXPECT_EQ(low[0].surviving_points, filtered.size() + 8u);
  EXPECT_NEAR(low[0].surviving_box.min_m.z(), -0.7f, 1e-5f);
}

TEST(EvaluationTest, PerfectClassifierScoresTheClustersMatchedToPeople) {
  TestSet test;
  test.people = 4;
  test.people_surviving = 3;
  auto cluster = [](std::uint32_t frame, std::uint32_t person, std::uint32_t person_surviving) {
    TestCluster c;
    c.frame = frame;
    c.person = person;
    c.person_surviving = person_surviving;
    return c;
  };
  test.clusters = {cluster(0, 0, 0), cluster(0, 5, 5), cluster(1, 5, 5), cluster(1, 0, 6), cluster(1, 0, 0)};
  // Strict: 2 of 4 people found at precision 1; surviving: 3 of 3.
  EXPECT_NEAR(score_perfect(test, TruthBox::kStrict).ap, 0.5, 1e-9);
  EXPECT_NEAR(score_perfect(test, TruthBox::kSurviving).ap, 1.0, 1e-9);
}

TEST(EvaluationTest, RecallIsBrokenDownByPostureGroupAndRange) {
  TestSet test;
  auto person = [](sim::Activity a, bool group, float range_m, bool clustered) {
    TestPerson p;
    p.truth_known = true;
    p.activity = a;
    p.in_group = group;
    p.range_m = range_m;
    p.counted = p.counted_surviving = true;
    p.clustered = p.clustered_surviving = clustered;
    p.human_sized_surviving = true;
    return p;
  };
  test.persons = {person(sim::Activity::kSitting, true, 3.0f, false), person(sim::Activity::kSitting, false, 7.0f, true),
                  person(sim::Activity::kWalking, true, 16.0f, true)};
  TestPerson small = person(sim::Activity::kWalking, false, 30.0f, false);
  small.counted = small.counted_surviving = false;  // don't care: in no row
  test.persons.push_back(small);
  const std::vector<RecallRow> rows = recall_breakdown(test);
  auto find = [&](const std::string& breakdown, const std::string& value) -> const RecallRow* {
    for (const RecallRow& r : rows) {
      if (r.breakdown == breakdown && r.value == value) return &r;
    }
    return nullptr;
  };
  ASSERT_NE(find("all", "all"), nullptr);
  EXPECT_EQ(find("all", "all")->people, 3u);
  EXPECT_EQ(find("all", "all")->clustered, 2u);
  EXPECT_EQ(find("posture", "sitting")->people, 2u);
  EXPECT_EQ(find("posture", "sitting")->clustered, 1u);
  EXPECT_EQ(find("group", "in group")->people, 2u);
  EXPECT_EQ(find("posture+group", "sitting in group")->clustered, 0u);
  EXPECT_EQ(find("range", ">15 m")->clustered_surviving, 1u);
  EXPECT_EQ(find("range", "10-15 m"), nullptr);  // nobody there
  EXPECT_EQ(find("posture", "standing"), nullptr);
}

TEST(EvaluationTest, ClassifierRecallCountsThePeopleAMatchedClusterScoringHighEnoughFinds) {
  TestSet test;
  auto person = [](std::uint32_t frame, std::uint32_t id, sim::Activity a, bool counted, bool clustered) {
    TestPerson p;
    p.frame = frame;
    p.id = id;
    p.truth_known = true;
    p.activity = a;
    p.range_m = 4.0f;
    p.counted = p.counted_surviving = counted;
    p.clustered = p.clustered_surviving = clustered;
    return p;
  };
  test.persons = {person(0, 5, sim::Activity::kSitting, true, true), person(0, 6, sim::Activity::kWalking, true, true),
                  person(1, 5, sim::Activity::kSitting, true, true), person(1, 7, sim::Activity::kStanding, true, false),
                  person(1, 8, sim::Activity::kWalking, false, false)};
  auto cluster = [](std::uint32_t frame, std::uint32_t id) {
    TestCluster c;
    c.frame = frame;
    c.person = id;
    return c;
  };
  // Person 5 twice in frame 0 (one cluster enough), 6 below the threshold, 5 in frame 1 at it; a
  // cluster on nobody and one on the don't-care person 8 find no one.
  test.clusters = {cluster(0, 5), cluster(0, 5), cluster(0, 6), cluster(1, 5), cluster(1, 0), cluster(1, 8)};
  const std::vector<double> scores = {0.9, 0.2, 0.4, 0.5, 0.99, 0.9};
  const std::vector<ClassifierRecallRow> rows = classifier_recall_breakdown(test, scores, 0.5);
  auto find = [&](const std::string& value) -> const ClassifierRecallRow* {
    for (const ClassifierRecallRow& r : rows) {
      if (r.value == value) return &r;
    }
    return nullptr;
  };
  ASSERT_NE(find("all"), nullptr);
  EXPECT_EQ(find("all")->people, 4u);
  EXPECT_EQ(find("all")->clustered, 3u);
  EXPECT_EQ(find("all")->found, 2u);
  EXPECT_EQ(find("sitting")->found, 2u);
  EXPECT_EQ(find("walking")->people, 1u);
  EXPECT_EQ(find("walking")->found, 0u);
  EXPECT_EQ(find("standing")->clustered, 0u);
  EXPECT_EQ(find("0-5 m")->found, 2u);
  EXPECT_EQ(find("5-10 m"), nullptr);  // nobody there
  // A higher threshold loses the person found at exactly 0.5.
  EXPECT_EQ(classifier_recall_breakdown(test, scores, 0.6).front().found, 1u);
}

// A hall recording of a few seconds through the whole test-set construction: every counted person
// is either clustered or has exactly one reason, the truth of every person is found, and the
// surviving box never counts fewer clustered people for lack of the lowest 0.2 m.
TEST(EvaluationTest, TestSetOfARenderedHallAccountsForEveryPerson) {
  const std::string dir = ::testing::TempDir() + "/motl_eval_hall";
  std::filesystem::remove_all(dir);
  const std::string path = std::string(MOTL_SOURCE_DIR) + "/config/scenes/hall.yaml";
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const sim::Scene scene = sim::parse_scene(text, path);
  constexpr TimeNs kStartNs = 1767268800LL * kNsPerS;
  {
    const sim::World world(scene, 4, 60.0);
    sim::Vlp16Renderer renderer(world, scene.vlp16, kStartNs, 4);
    sim::RecordingWriter writer(dir, world, renderer, sim::RecordingInfo{path, text, 4, 4.0, kStartNs});
    sim::RenderedPacket packet;
    for (int i = 0; i < 4 * 754; ++i) {
      renderer.render(packet);
      writer.add(packet);
    }
    writer.finish();
  }
  TestSetOptions options;
  options.frames = 10;
  const TestSet test = build_test_set(dir, daemon::Detection3dStageOptions{}, options);
  EXPECT_EQ(test.frames, 10u);
  EXPECT_GT(test.people, 50u);  // about 15 people in view
  std::size_t counted = 0, clustered = 0, sitting = 0, grouped = 0;
  std::array<std::size_t, kMissKinds> misses{};
  for (const TestPerson& p : test.persons) {
    EXPECT_TRUE(p.truth_known) << p.id;
    EXPECT_LE(p.surviving_points, p.points);
    if (!p.counted) continue;
    ++counted;
    clustered += p.clustered;
    sitting += p.activity == sim::Activity::kSitting;
    grouped += p.in_group;
    EXPECT_EQ(p.clustered, p.miss == Miss::kNone) << p.id;
    ++misses[static_cast<std::size_t>(p.miss)];
  }
  EXPECT_EQ(counted, test.people);
  EXPECT_EQ(clustered, test.people_clustered);
  EXPECT_EQ(misses[0], clustered);
  EXPECT_GT(sitting, 0u);
  EXPECT_GT(grouped, 0u);
  EXPECT_LE(test.people_human_sized, test.people);
  EXPECT_GE(test.clustering_recall_surviving() + 0.05, test.clustering_recall());
  const std::vector<RecallRow> rows = recall_breakdown(test);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front().value, "all");
  EXPECT_EQ(rows.front().people, test.people);
  std::size_t total = 0;
  for (const std::size_t n : rows.front().misses) total += n;
  EXPECT_EQ(total, test.people);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace motl::tools
