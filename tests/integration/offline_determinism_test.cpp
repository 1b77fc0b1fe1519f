// `motl run --deterministic` and `motl eval` as users run them: the same recording gives the
// same models, byte for byte, and the same tables, run after run.

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace {

using namespace motl::test;

class OfflineDeterminismTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = (fs::temp_directory_path() / "motl-determinism-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    render("train", "1", "30", true);  // with the Xtion, for the "all" mode
    render("test", "2", "10");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static void render(const std::string& name, const std::string& seed, const std::string& seconds,
                     bool xtion = false) {
    std::vector<std::string> args = {MOTL_TOOL_PATH, "sim", "--scene",
                                     std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml", "--seed", seed,
                                     "--duration", seconds, "--out", (dir_ / name).string(), "--quiet"};
    if (xtion) args.push_back("--xtion");
    ASSERT_EQ(run(args, name + "-sim"), 0) << read_text(dir_ / (name + "-sim.err"));
  }

  // Runs a command to completion; its exit code (-1 on timeout or signal).
  static int run(const std::vector<std::string>& args, const std::string& log) {
    const pid_t pid = spawn(args, dir_ / (log + ".out"), dir_ / (log + ".err"));
    const int status = wait_for(pid, std::chrono::seconds(600));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  static fs::path dir_;
};

fs::path OfflineDeterminismTest::dir_;

TEST_F(OfflineDeterminismTest, TwoDeterministicRunsGiveIdenticalModels) {
  for (const char* out : {"run-a", "run-b"}) {
    ASSERT_EQ(run({MOTL_TOOL_PATH, "run", "--recording", (dir_ / "train").string(), "--out", (dir_ / out).string(),
                   "--deterministic", "--quiet", "--set", "learner.batch_positives=40", "--set",
                   "learner.batch_negatives=40"},
                  out),
              0)
        << read_text(dir_ / (std::string(out) + ".err"));
  }
  std::size_t models = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "run-a")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("model-", 0) != 0) continue;
    ++models;
    EXPECT_EQ(read_text(entry.path()), read_text(dir_ / "run-b" / name)) << name;
  }
  EXPECT_GE(models, 2u);  // at least two iterations in 30 s
  EXPECT_EQ(read_text(dir_ / "run-a" / "iterations.csv"), read_text(dir_ / "run-b" / "iterations.csv"));
  EXPECT_EQ(read_text(dir_ / "run-a" / "samples.bin"), read_text(dir_ / "run-b" / "samples.bin"));
}

TEST_F(OfflineDeterminismTest, BackgroundTrainingAlsoLearnsAndSavesItsState) {
  // Without --deterministic the learner thread trains while detection goes on, as in motld.
  ASSERT_EQ(run({MOTL_TOOL_PATH, "run", "--recording", (dir_ / "train").string(), "--out",
                 (dir_ / "run-bg").string(), "--quiet", "--set", "learner.batch_positives=40", "--set",
                 "learner.batch_negatives=40"},
                "run-bg"),
            0)
      << read_text(dir_ / "run-bg.err");
  EXPECT_TRUE(fs::exists(dir_ / "run-bg" / "model.bin"));
  EXPECT_TRUE(fs::exists(dir_ / "run-bg" / "model-1.bin"));
  EXPECT_TRUE(fs::exists(dir_ / "run-bg" / "samples.bin"));
  const std::string out = read_text(dir_ / "run-bg.out");
  EXPECT_NE(out.find(" iterations"), std::string::npos) << out;
  EXPECT_EQ(out.find(", 0 iterations"), std::string::npos) << out;
}

TEST_F(OfflineDeterminismTest, TwoEvaluationsGiveIdenticalTables) {
  for (const char* out : {"eval-a", "eval-b"}) {
    ASSERT_EQ(run({MOTL_TOOL_PATH, "eval", "--train", (dir_ / "train").string(), "--test", (dir_ / "test").string(),
                   "--out", (dir_ / out).string(), "--iterations", "2", "--test-frames", "20", "--baseline-samples",
                   "300", "--mode", "3d-only,all", "--quiet", "--set", "learner.batch_positives=40", "--set",
                   "learner.batch_negatives=40"},
                  out),
              0)
        << read_text(dir_ / (std::string(out) + ".err"));
  }
  for (const char* file :
       {"results.csv", "results.md", "recall.csv", "pr_online_3d_only.csv", "pr_online_all.csv", "pr_offline.csv",
        "ap.svg", "pr.svg", "ap.png", "pr.png"}) {
    const std::string a = read_text(dir_ / "eval-a" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, read_text(dir_ / "eval-b" / file)) << file;
  }
  // The figures are real images: an SVG document and a 640x440 PNG.
  EXPECT_NE(read_text(dir_ / "eval-a" / "ap.svg").find("<svg"), std::string::npos);
  const std::string png = read_text(dir_ / "eval-a" / "pr.png");
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(16, 8), std::string("\0\0\x02\xf8\0\0\x01\xb8", 8));  // IHDR width 760, height 440
  // The table has the two online iterations and the offline baseline, with APs in [0, 1].
  const std::string csv = read_text(dir_ / "eval-a" / "results.csv");
  EXPECT_EQ(csv.rfind("mode,classifier,iteration,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n3d-only,online,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n3d-only,online,2,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\noffline,offline,0,300,300,"), std::string::npos) << csv;
  // The "all" mode learned from the three sensors' recording, and the report says which of the
  // paper's observations hold.
  EXPECT_NE(csv.find("\nall,online,1,"), std::string::npos) << csv;
  const std::string md = read_text(dir_ / "eval-a" / "results.md");
  EXPECT_NE(md.find("### The paper's observations, here"), std::string::npos) << md;
  EXPECT_NE(md.find("\"all\" (3D + 2D + RGB-D) ends above every other combination: "), std::string::npos) << md;
  // After the first nine columns: the surviving-box scores and the segmentation's ceiling; the
  // old baseline and the perfect classifier as rows of their own.
  EXPECT_EQ(csv.rfind("mode,classifier,iteration,positives,negatives,wrong_positives,wrong_positive_rate,ap,"
                      "clustering_recall,ap_surviving,clustering_recall_surviving,human_sized_share\n",
                      0),
            0u)
      << csv;
  EXPECT_NE(csv.find("\noffline,offline_any_negatives,0,300,300,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nceiling,perfect,0,"), std::string::npos) << csv;
  const std::string recall = read_text(dir_ / "eval-a" / "recall.csv");
  EXPECT_EQ(recall.rfind("breakdown,value,people,clustered,recall,", 0), 0u) << recall;
  for (const char* row : {"\nall,all,", "\nposture,walking,", "\ngroup,", "\nrange,0-5 m,"}) {
    EXPECT_NE(recall.find(row), std::string::npos) << row << "\n" << recall;
  }
}

// `motl train-upper-body` as the shipped template was made: the same arguments give the same
// file, byte for byte, and the held-out report is printed.
TEST_F(OfflineDeterminismTest, TrainingTheUpperBodyTemplateTwiceGivesTheSameFile) {
  for (const char* out : {"ub-a", "ub-b"}) {
    ASSERT_EQ(run({MOTL_TOOL_PATH, "train-upper-body", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/corridor.yaml",
                   "--seed", "9311", "--seconds", "20", "--every", "10", "--test-seed", "9312", "--test-seconds", "5",
                   "--out", (dir_ / (std::string(out) + ".template")).string(), "--quiet"},
                  out),
              0)
        << read_text(dir_ / (std::string(out) + ".err"));
  }
  const std::string a = read_text(dir_ / "ub-a.template");
  ASSERT_GT(a.size(), 36u);
  EXPECT_EQ(a.substr(0, 8), "MOTLUBTP");
  EXPECT_EQ(a, read_text(dir_ / "ub-b.template"));
  const std::string report = read_text(dir_ / "ub-a.out");
  EXPECT_NE(report.find("template 30x30 from "), std::string::npos) << report;
  EXPECT_NE(report.find("| all |"), std::string::npos) << report;
  // A file that cannot be written is a clear error and a non-zero exit, not a crash.
  EXPECT_EQ(run({MOTL_TOOL_PATH, "train-upper-body", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/corridor.yaml",
                 "--seed", "9311", "--seconds", "2", "--out", (dir_ / "no-such-dir" / "t.template").string(), "--quiet"},
                "ub-bad"),
            1);
  EXPECT_NE(read_text(dir_ / "ub-bad.err").find("cannot write"), std::string::npos) << read_text(dir_ / "ub-bad.err");
}

}  // namespace
