// Annotated frames as a user builds them: `motl annotate export` writes each frame as a PCD file
// and a draft whose candidate boxes are the pipeline's clusters; `motl eval --test-annotations`
// refuses the draft until every candidate is decided, then scores on it; boxes may be given in
// base_link; a malformed file is refused with its file, line and what is wrong.

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace {

using namespace motl::test;
using nlohmann::json;

class AnnotationsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = make_temp_dir("motl-annotations");
    ASSERT_FALSE(dir_.empty());
    for (const auto& [name, seed, seconds] : {std::tuple<const char*, const char*, const char*>{"train", "51", "20"},
                                              std::tuple<const char*, const char*, const char*>{"test", "52", "10"}}) {
      ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                     "--seed", seed, "--duration", seconds, "--out", (dir_ / name).string(), "--quiet"},
                    std::string("sim-") + name),
                0);
    }
  }
  static void TearDownTestSuite() {
    if (!failed_) fs::remove_all(dir_);
    else std::fprintf(stderr, "kept %s for inspection\n", dir_.c_str());
  }
  void TearDown() override { failed_ = failed_ || HasFailure(); }

  static int run(const std::vector<std::string>& args, const std::string& log) { return run_logged(args, dir_, log); }
  // motl eval on the test recording's annotated frames; its exit code.
  static int eval(const fs::path& annotations, const std::string& name) {
    return run({MOTL_TOOL_PATH, "eval", "--train", (dir_ / "train").string(), "--test", (dir_ / "test").string(),
                "--test-annotations", annotations.string(), "--iterations", "1", "--set", "learner.batch_positives=30",
                "--set", "learner.batch_negatives=30", "--baseline-samples", "200", "--quiet", "--out",
                (dir_ / name).string()},
               name);
  }
  static std::vector<std::string> lines(const fs::path& path) {
    std::vector<std::string> out;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }
  static void write_lines(const fs::path& path, const std::vector<std::string>& text) {
    std::ofstream out(path, std::ios::trunc);
    for (const std::string& line : text) out << line << "\n";
  }
  // The AP column of results.csv's rows.
  static std::vector<double> aps(const std::string& name) {
    std::vector<double> out;
    for (const std::string& line : lines(dir_ / name / "results.csv")) {
      if (line.rfind("mode,", 0) == 0) continue;
      std::stringstream cells(line);
      std::string cell;
      for (int c = 0; c <= 7 && std::getline(cells, cell, ','); ++c) {
        if (c == 7) out.push_back(std::stod(cell));
      }
    }
    return out;
  }

  static fs::path dir_;
  static bool failed_;
};

fs::path AnnotationsTest::dir_;
bool AnnotationsTest::failed_ = false;

TEST_F(AnnotationsTest, AnExportedDraftIsReviewedThenScored) {
  const fs::path out = dir_ / "draft";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "export", "--recording", (dir_ / "test").string(), "--frames", "6",
                 "--out", out.string(), "--quiet"},
                "export"),
            0)
      << read_text(dir_ / "export.err");
  const std::vector<std::string> draft = lines(out / "annotations.jsonl");
  ASSERT_EQ(draft.size(), 6u);
  std::size_t candidates = 0;
  for (const std::string& line : draft) {
    const json j = json::parse(line);
    const std::int64_t stamp = j.at("stamp_ns").get<std::int64_t>();
    // The frame as a PCD file named by its stamp: a header, then as many points as it says.
    const std::vector<std::string> pcd = lines(out / "frames" / (std::to_string(stamp) + ".pcd"));
    ASSERT_GT(pcd.size(), 11u) << stamp;
    EXPECT_EQ(pcd[2], "FIELDS x y z intensity");
    ASSERT_EQ(pcd[9].rfind("POINTS ", 0), 0u);
    const std::size_t points = std::stoul(pcd[9].substr(7));
    EXPECT_GT(points, 10000u);
    EXPECT_EQ(pcd.size(), 11 + points);
    for (const json& b : j.at("boxes")) {
      EXPECT_EQ(b.at("category"), "candidate");
      ++candidates;
    }
  }
  EXPECT_GT(candidates, 6u);
  EXPECT_NE(read_text(dir_ / "export.out").find(std::to_string(candidates) + " candidate boxes to review"),
            std::string::npos);

  // Unreviewed: refused, naming the line and the box.
  EXPECT_EQ(eval(out / "annotations.jsonl", "eval-draft"), 1);
  EXPECT_NE(read_text(dir_ / "eval-draft.err").find((out / "annotations.jsonl").string() + ":1: box 0 is still a candidate"),
            std::string::npos)
      << read_text(dir_ / "eval-draft.err");

  // Reviewed (every candidate a pedestrian, the first frame's first box dropped): scored.
  std::vector<std::string> reviewed;
  for (std::size_t i = 0; i < draft.size(); ++i) {
    json j = json::parse(draft[i]);
    if (i == 0 && !j["boxes"].empty()) j["boxes"].erase(0);
    for (json& b : j["boxes"]) b["category"] = "pedestrian";
    reviewed.push_back(j.dump());
  }
  write_lines(dir_ / "reviewed.jsonl", reviewed);
  ASSERT_EQ(eval(dir_ / "reviewed.jsonl", "eval-reviewed"), 0) << read_text(dir_ / "eval-reviewed.err");
  EXPECT_NE(read_text(dir_ / "eval-reviewed" / "results.md").find("Test set: 6 revolutions"), std::string::npos);
  // Every pedestrian is a candidate cluster's own box: a perfect classifier finds nearly all of
  // them (a cluster of fewer than 10 returns is don't care).
  const std::vector<double> ap = aps("eval-reviewed");
  ASSERT_FALSE(ap.empty());
  EXPECT_GT(ap.back(), 0.9);
}

// The paper's own annotation tool (L-CAS cloud_annotation_tool) writes one STAMP.txt beside each
// STAMP.pcd: those labels become annotations.jsonl and score as the same boxes written directly.
TEST_F(AnnotationsTest, LabelsOfTheLcasAnnotationToolAreImported) {
  const fs::path out = dir_ / "lcas";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "export", "--recording", (dir_ / "test").string(), "--frames", "4",
                 "--out", out.string(), "--quiet"},
                "lcas-export"),
            0);
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "truth", "--recording", (dir_ / "test").string(), "--frames", "4", "--out",
                 (dir_ / "lcas-truth.jsonl").string()},
                "lcas-truth"),
            0);
  // The truth's boxes written as the tool writes them, for three of the four frames.
  const std::vector<std::string> truth = lines(dir_ / "lcas-truth.jsonl");
  ASSERT_EQ(truth.size(), 4u);
  std::vector<std::string> expected;
  for (std::size_t i = 0; i < 3; ++i) {
    const json j = json::parse(truth[i]);
    const std::string stamp = std::to_string(j["stamp_ns"].get<std::int64_t>());
    ASSERT_TRUE(fs::exists(out / "frames" / (stamp + ".pcd"))) << stamp;
    std::ofstream txt(out / "frames" / (stamp + ".txt"));
    txt.precision(9);
    for (const json& b : j["boxes"]) {
      const json &lo = b["min"], &hi = b["max"];
      txt << (b["category"] == "pedestrian" ? "pedestrian" : "DontCare");
      for (int k = 0; k < 3; ++k) txt << " " << (lo[k].get<double>() + hi[k].get<double>()) / 2;
      for (int k = 0; k < 3; ++k) txt << " " << lo[k].get<double>();
      for (int k = 0; k < 3; ++k) txt << " " << hi[k].get<double>();
      txt << " 0\n";
    }
    expected.push_back(truth[i]);
  }
  const fs::path imported = dir_ / "lcas.jsonl";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "import-lcas", (out / "frames").string(), "--out", imported.string()},
                "lcas-import"),
            0)
      << read_text(dir_ / "lcas-import.err");
  EXPECT_NE(read_text(dir_ / "lcas-import.out").find("3 frames"), std::string::npos) << read_text(dir_ / "lcas-import.out");
  EXPECT_NE(read_text(dir_ / "lcas-import.out").find("1 frames without labels left out"), std::string::npos);
  // Box for box the truth's (the tool's DontCare is dont_care).
  EXPECT_EQ(lines(imported), expected);
  write_lines(dir_ / "lcas-expected.jsonl", expected);
  ASSERT_EQ(eval(imported, "eval-lcas"), 0) << read_text(dir_ / "eval-lcas.err");
  ASSERT_EQ(eval(dir_ / "lcas-expected.jsonl", "eval-lcas-expected"), 0);
  EXPECT_EQ(aps("eval-lcas"), aps("eval-lcas-expected"));

  // A malformed label file: its file and line.
  const json first = json::parse(truth[0]);
  std::ofstream(out / "frames" / (std::to_string(first["stamp_ns"].get<std::int64_t>()) + ".txt"), std::ios::app)
      << "pedestrian 1 2 3\n";
  EXPECT_EQ(run({MOTL_TOOL_PATH, "annotate", "import-lcas", (out / "frames").string(), "--out", imported.string()},
                "lcas-bad"),
            1);
  EXPECT_NE(read_text(dir_ / "lcas-bad.err").find(".txt:" + std::to_string(first["boxes"].size() + 1) +
                                                  ": expected 11 fields"),
            std::string::npos)
      << read_text(dir_ / "lcas-bad.err");
}

TEST_F(AnnotationsTest, BoxesInBaseLinkScoreAsTheSameBoxesInTheSensorFrame) {
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "truth", "--recording", (dir_ / "test").string(), "--frames", "20",
                 "--out", (dir_ / "truth.jsonl").string()},
                "truth"),
            0)
      << read_text(dir_ / "truth.err");
  // atrium.yaml's VLP-16 sits level at (0.1, 0, 0.85) on base_link.
  std::vector<std::string> moved;
  for (const std::string& line : lines(dir_ / "truth.jsonl")) {
    json j = json::parse(line);
    j["frame"] = "base_link";
    for (json& b : j["boxes"]) {
      for (const char* corner : {"min", "max"}) {
        b[corner][0] = b[corner][0].get<double>() + 0.1;
        b[corner][2] = b[corner][2].get<double>() + 0.85;
      }
    }
    moved.push_back(j.dump());
  }
  write_lines(dir_ / "base_link.jsonl", moved);
  ASSERT_EQ(eval(dir_ / "truth.jsonl", "eval-sensor"), 0) << read_text(dir_ / "eval-sensor.err");
  ASSERT_EQ(eval(dir_ / "base_link.jsonl", "eval-base"), 0) << read_text(dir_ / "eval-base.err");
  const std::vector<double> sensor = aps("eval-sensor"), base = aps("eval-base");
  ASSERT_EQ(sensor.size(), base.size());
  ASSERT_GE(sensor.size(), 3u);
  for (std::size_t i = 0; i < sensor.size(); ++i) EXPECT_NEAR(sensor[i], base[i], 0.003) << i;
  EXPECT_GT(sensor.back(), 0.3);  // the ceiling: real scores, not zeros
}

TEST_F(AnnotationsTest, MalformedFilesAreRefusedWithFileLineAndReason) {
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "truth", "--recording", (dir_ / "test").string(), "--frames", "3",
                 "--out", (dir_ / "good.jsonl").string()},
                "good"),
            0);
  const std::vector<std::string> good = lines(dir_ / "good.jsonl");
  ASSERT_EQ(good.size(), 3u);
  const json first = json::parse(good[0]);
  const std::string stamp = std::to_string(first["stamp_ns"].get<std::int64_t>());
  const auto with_box = [&](const std::string& box) {
    return "{\"stamp_ns\": " + stamp + ", \"boxes\": [" + box + "]}";
  };
  const std::string box = R"({"category": "pedestrian", "min": [1, 1, -0.8], "max": [1.5, 1.5, 1]})";
  for (const auto& [name, text, reason] : std::vector<std::tuple<std::string, std::vector<std::string>, std::string>>{
           {"not-json", {"# a comment is fine", "{\"stamp_ns\": 1,"}, ":2: "},
           {"no-stamp", {R"({"boxes": []})"}, ":1: [json.exception.out_of_range.403] key 'stamp_ns' not found"},
           {"category", {with_box(R"({"category": "person", "min": [1, 1, -0.8], "max": [1.5, 1.5, 1]})")},
            ":1: boxes[0].category 'person' (pedestrian, group, dont_care or candidate)"},
           {"min-max", {with_box(R"({"category": "pedestrian", "min": [1, 1, 1], "max": [1.5, 1.5, -0.8]})")},
            ":1: boxes[0].min is not below max on every axis"},
           {"unknown-key", {with_box(R"({"category": "pedestrian", "min": [1, 1, -1], "max": [2, 2, 1], "yaw": 0})")},
            ":1: unknown key boxes[0].yaw"},
           {"frame", {"{\"stamp_ns\": " + stamp + ", \"frame\": \"odom\", \"boxes\": []}"},
            ":1: frame 'odom' (sensor or base_link)"},
           {"order", {good[1], good[0]}, ":2: stamp_ns " + stamp + " is not after the frame of line 1"},
           {"no-revolution", {with_box(box), R"({"stamp_ns": 1000, "boxes": []})"}, ""},
           {"empty", {"# nothing annotated"}, ": no annotated frames"}}) {
    write_lines(dir_ / (name + ".jsonl"), text);
    EXPECT_EQ(eval(dir_ / (name + ".jsonl"), "bad-" + name), 1) << name;
    const std::string err = read_text(dir_ / ("bad-" + name + ".err"));
    EXPECT_NE(err.find((dir_ / (name + ".jsonl")).string() + reason), std::string::npos) << name << ": " << err;
  }
  // A frame no revolution ends near: named by its line and stamp (stamps in order: 1000 first).
  write_lines(dir_ / "no-revolution.jsonl", {R"({"stamp_ns": 1000, "boxes": []})", with_box(box)});
  EXPECT_EQ(eval(dir_ / "no-revolution.jsonl", "bad-no-revolution"), 1);
  EXPECT_NE(read_text(dir_ / "bad-no-revolution.err").find(":1: no revolution of " + (dir_ / "test").string() +
                                                            " ends within 50 ms of stamp_ns 1000"),
            std::string::npos)
      << read_text(dir_ / "bad-no-revolution.err");
}

}  // namespace
