// `motl bench` and `motl train-legs` as users run them: --help, bad command lines (exit 2 with the
// reason), and a short real run of each that prints its figures or writes its model.

#include <gtest/gtest.h>

#include <string>

#include "process_util.hpp"

namespace {

using namespace motl::test;

const std::string kMotl = MOTL_TOOL_PATH;
const std::string kSource = MOTL_SOURCE_DIR;

class MotlCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir("motl-commands");
    ASSERT_FALSE(dir_.empty());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string out(const std::string& log) const { return read_text(dir_ / (log + ".out")); }
  std::string err(const std::string& log) const { return read_text(dir_ / (log + ".err")); }
  fs::path dir_;
};

TEST_F(MotlCommandsTest, BenchListsItsStagesAndRefusesBadCommandLines) {
  ASSERT_EQ(run_logged({kMotl, "bench", "--help"}, dir_, "help"), 0);
  for (const char* stage : {"clustering", "pipeline", "training", "legs", "upper-body", "scip", "bag", "tracker"})
    EXPECT_NE(out("help").find(stage), std::string::npos) << stage << "\n" << out("help");
  EXPECT_EQ(run_logged({kMotl, "bench"}, dir_, "none"), 2);
  EXPECT_NE(err("none").find("stage is required"), std::string::npos) << err("none");
  EXPECT_EQ(run_logged({kMotl, "bench", "warp-drive"}, dir_, "unknown"), 2);
  EXPECT_NE(err("unknown").find("warp-drive"), std::string::npos) << err("unknown");
  EXPECT_EQ(run_logged({kMotl, "bench", "tracker", "--seconds", "0"}, dir_, "zero"), 2);
  EXPECT_NE(err("zero").find("--seconds"), std::string::npos) << err("zero");
  EXPECT_EQ(run_logged({kMotl, "bench", "tracker", "--repetitions", "0"}, dir_, "reps"), 2);
  EXPECT_EQ(run_logged({kMotl, "bench", "tracker", "--scene", "no-such-scene.yaml"}, dir_, "scene"), 2);
  EXPECT_NE(err("scene").find("no-such-scene.yaml"), std::string::npos) << err("scene");
  EXPECT_EQ(run_logged({kMotl, "bench", "tracker", "--frobnicate", "1"}, dir_, "extra"), 2);
}

TEST_F(MotlCommandsTest, BenchRunsAStageAndPrintsItsFigures) {
  ASSERT_EQ(run_logged({kMotl, "bench", "clustering", "--seconds", "1", "--repetitions", "1", "--seed", "3"}, dir_,
                       "clustering"),
            0)
      << err("clustering");
  EXPECT_NE(out("clustering").find("identical"), std::string::npos) << out("clustering");
}

TEST_F(MotlCommandsTest, TrainLegsRefusesBadCommandLinesAndTrainsOnARecording) {
  ASSERT_EQ(run_logged({kMotl, "train-legs", "--help"}, dir_, "help"), 0);
  EXPECT_NE(out("help").find("--recording"), std::string::npos) << out("help");
  EXPECT_EQ(run_logged({kMotl, "train-legs", "--out", (dir_ / "m.bin").string()}, dir_, "no-rec"), 2);
  EXPECT_NE(err("no-rec").find("--recording is required"), std::string::npos) << err("no-rec");
  EXPECT_EQ(run_logged({kMotl, "train-legs", "--recording", (dir_ / "absent").string(), "--out", "m.bin"}, dir_,
                       "absent"),
            2);
  EXPECT_NE(err("absent").find("absent"), std::string::npos) << err("absent");

  ASSERT_EQ(run_logged({kMotl, "sim", "--scene", kSource + "/config/scenes/atrium.yaml", "--seed", "41", "--duration",
                        "12", "--out", (dir_ / "rec").string(), "--quiet"},
                       dir_, "sim"),
            0)
      << err("sim");
  EXPECT_EQ(run_logged({kMotl, "train-legs", "--recording", (dir_ / "rec").string(), "--out", "m.bin", "--every",
                        "0"},
                       dir_, "every"),
            2);
  const fs::path model = dir_ / "legs.bin";
  ASSERT_EQ(run_logged({kMotl, "train-legs", "--recording", (dir_ / "rec").string(), "--out", model.string(),
                        "--every", "4", "--quiet"},
                       dir_, "train"),
            0)
      << err("train");
  EXPECT_GT(fs::file_size(model), 1000u);
  EXPECT_NE(out("train").find("held-out"), std::string::npos) << out("train");
  EXPECT_TRUE(err("train").empty()) << err("train");  // --quiet
}

}  // namespace
