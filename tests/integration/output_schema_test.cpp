// motld's output messages (README "Output") against their documented JSON Schema
// (config/schema/motld-output.schema.json), checked by Debian's python3-jsonschema: `motl run
// --tracks --detections` writes them for analysis with every detector; a message that breaks the
// schema is caught, so the check can fail. (multisensor_test checks a live motld's datagrams.)

#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <string>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace {

using namespace motl::test;
using nlohmann::json;

class OutputSchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir("motl-output-schema");
    ASSERT_FALSE(dir_.empty());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
    else std::fprintf(stderr, "kept %s for inspection\n", dir_.c_str());
  }
  int run(const std::vector<std::string>& args, const std::string& log) { return run_logged(args, dir_, log); }
  int validate(const fs::path& file, const std::string& log) {
    return run({"/usr/bin/python3", std::string(MOTL_SOURCE_DIR) + "/tests/integration/validate_json_lines.py",
                std::string(MOTL_SOURCE_DIR) + "/config/schema/motld-output.schema.json", file.string()},
               log);
  }
  fs::path dir_;
};

TEST_F(OutputSchemaTest, RunWritesTracksAndDetectionsThatFollowTheSchema) {
  ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml", "--seed",
                 "61", "--duration", "8", "--xtion", "--out", (dir_ / "rec").string(), "--quiet"},
                "sim"),
            0)
      << read_text(dir_ / "sim.err");
  const fs::path tracks = dir_ / "tracks.jsonl";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "run", "--recording", (dir_ / "rec").string(), "--mode", "all", "--deterministic",
                 "--quiet", "--tracks", tracks.string(), "--detections", "--out", (dir_ / "run").string()},
                "run"),
            0)
      << read_text(dir_ / "run.err");
  EXPECT_FALSE(fs::exists(tracks.string() + ".tmp"));
  ASSERT_EQ(validate(tracks, "validate"), 0) << read_text(dir_ / "validate.out") << read_text(dir_ / "validate.err");

  // What the lines hold: one tracks message per tracked revolution, every detector's frames, and
  // tracks that more than one sensor fed.
  std::map<std::string, std::size_t> count;
  std::size_t lines = 0, fused = 0;
  std::int64_t last_stamp = 0;
  bool in_order = true;
  std::ifstream in(tracks);
  for (std::string line; std::getline(in, line); ++lines) {
    const json doc = json::parse(line);
    const std::string kind = doc["type"] == "tracks" ? "tracks" : doc["detector"].get<std::string>();
    ++count[kind];
    if (doc["type"] != "tracks") continue;
    in_order = in_order && doc["stamp_ns"].get<std::int64_t>() >= last_stamp;
    last_stamp = doc["stamp_ns"].get<std::int64_t>();
    for (const json& t : doc["tracks"]) fused += t["seen_by"].size() > 1;
  }
  EXPECT_EQ(read_text(dir_ / "validate.out"), std::to_string(lines) + " valid\n");
  EXPECT_EQ(count["lidar3d"], 80u);  // 8 s at 10 Hz
  EXPECT_GT(count["legs2d"], 300u);  // 40 Hz
  EXPECT_GT(count["upper_body_rgbd"], 200u);  // 30 Hz
  EXPECT_GE(count["tracks"], 80u);
  EXPECT_TRUE(in_order);
  EXPECT_GT(fused, 0u);

  // Without --detections: the tracks alone.
  const fs::path only = dir_ / "only-tracks.jsonl", csv = dir_ / "tracks.csv";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "run", "--recording", (dir_ / "rec").string(), "--mode", "all", "--deterministic",
                 "--quiet", "--tracks", only.string(), "--tracks-csv", csv.string(), "--out", (dir_ / "run2").string()},
                "run2"),
            0);
  EXPECT_EQ(read_text(only).find("\"type\":\"detections\""), std::string::npos);
  EXPECT_NE(read_text(only).find("\"type\":\"tracks\""), std::string::npos);

  // The CSV holds the same track states, one row each, in the same order.
  std::vector<json> states;
  {
    std::ifstream lines_in(only);
    for (std::string line; std::getline(lines_in, line);) {
      const json doc = json::parse(line);
      for (const json& t : doc["tracks"]) states.push_back({{"stamp_ns", doc["stamp_ns"]}, {"track", t}});
    }
  }
  std::ifstream rows(csv);
  std::string header;
  std::getline(rows, header);
  EXPECT_EQ(header, "stamp_ns,track_id,x_m,y_m,vx_mps,vy_mps,x_robot_m,y_robot_m,frame,model_iteration,"
                    "updates_lidar3d,updates_legs2d,updates_upper_body_rgbd");
  std::size_t n = 0;
  for (std::string row; std::getline(rows, row); ++n) {
    ASSERT_LT(n, states.size());
    std::stringstream fields(row);
    std::vector<std::string> f;
    for (std::string v; std::getline(fields, v, ',');) f.push_back(v);
    ASSERT_EQ(f.size(), 13u) << row;
    const json& t = states[n]["track"];
    EXPECT_EQ(std::stoll(f[0]), states[n]["stamp_ns"].get<long long>()) << row;
    EXPECT_EQ(std::stoull(f[1]), t["id"].get<unsigned long long>()) << row;
    EXPECT_NEAR(std::stod(f[2]), t["x"].get<double>(), 1e-3) << row;
    EXPECT_NEAR(std::stod(f[7]), t["y_robot"].get<double>(), 1e-3) << row;
    EXPECT_EQ(f[8], "odom");
  }
  EXPECT_EQ(n, states.size());
  EXPECT_GT(n, 100u);
  EXPECT_FALSE(fs::exists(csv.string() + ".tmp"));
}

// The same tracks as ROS messages (motl run --tracks-bag), as bayes_people_tracker publishes them:
// Debian's Python rosbag and genpy read them back, position for position the JSON's tracks.
TEST_F(OutputSchemaTest, RunWritesTheTracksAsRosMessagesToo) {
  ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml", "--seed",
                 "62", "--duration", "6", "--out", (dir_ / "rec").string(), "--quiet"},
                "sim"),
            0);
  const fs::path jsonl = dir_ / "tracks.jsonl", bag = dir_ / "tracks.bag";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "run", "--recording", (dir_ / "rec").string(), "--mode", "3d+2d", "--deterministic",
                 "--quiet", "--tracks", jsonl.string(), "--tracks-bag", bag.string(), "--detections", "--out",
                 (dir_ / "run").string()},
                "run"),
            0)
      << read_text(dir_ / "run.err");
  ASSERT_EQ(run({"/usr/bin/python3", std::string(MOTL_SOURCE_DIR) + "/tests/integration/rosbag_fixture.py", "tracks",
                 bag.string()},
                "read"),
            0)
      << read_text(dir_ / "read.err");
  const json ros = json::parse(read_text(dir_ / "read.out"));
  std::vector<json> messages;
  std::ifstream in(jsonl);
  for (std::string line; std::getline(in, line);) {
    json doc = json::parse(line);
    if (doc["type"] == "tracks") messages.push_back(std::move(doc));
  }
  ASSERT_EQ(ros["poses"].size(), messages.size());
  ASSERT_EQ(ros["markers"].size(), messages.size());
  ASSERT_GE(messages.size(), 60u);
  std::size_t tracks = 0;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const json& poses = ros["poses"][i];
    const json& markers = ros["markers"][i];
    const json& want = messages[i]["tracks"];
    EXPECT_EQ(poses[0].get<std::int64_t>(), messages[i]["stamp_ns"].get<std::int64_t>()) << i;
    EXPECT_EQ(poses[1], messages[i]["frame"]) << i;
    ASSERT_EQ(poses[2].size(), want.size()) << i;
    ASSERT_EQ(markers.size(), 1 + 3 * want.size()) << i;
    EXPECT_EQ(markers[0][3].get<int>(), 3);  // DELETEALL first
    for (std::size_t k = 0; k < want.size(); ++k, ++tracks) {
      EXPECT_NEAR(poses[2][k][0].get<double>(), want[k]["x"].get<double>(), 6e-4);
      EXPECT_NEAR(poses[2][k][1].get<double>(), want[k]["y"].get<double>(), 6e-4);
      const json& cylinder = markers[1 + 3 * k];
      EXPECT_EQ(cylinder[0], "tracks");
      EXPECT_EQ(cylinder[1].get<std::uint64_t>(), want[k]["id"].get<std::uint64_t>());
      EXPECT_EQ(cylinder[2].get<int>(), 3);  // CYLINDER
      const std::string label = markers[3 + 3 * k][6];
      EXPECT_EQ(label.rfind(std::to_string(want[k]["id"].get<std::uint64_t>()) + " ", 0), 0u) << label;
    }
  }
  EXPECT_GT(tracks, 100u);
  EXPECT_EQ(ros["detections"]["/motl/detections/lidar3d"].get<int>(), 60);
  EXPECT_GT(ros["detections"]["/motl/detections/legs2d"].get<int>(), 200);
}

TEST_F(OutputSchemaTest, AMessageThatBreaksTheSchemaIsCaught) {
  const fs::path file = dir_ / "bad.jsonl";
  std::ofstream(file)
      << R"({"type":"tracks","stamp_ns":1,"frame":"odom","model_iteration":-1,"tracks":[]})" "\n"
      << R"({"type":"tracks","stamp_ns":2,"frame":"map","model_iteration":-1,"tracks":[]})" "\n";
  EXPECT_EQ(validate(file, "bad"), 1);
  EXPECT_NE(read_text(dir_ / "bad.out").find(file.string() + ":2: frame: 'map' is not one of ['odom', 'robot']"),
            std::string::npos)
      << read_text(dir_ / "bad.out");
  std::ofstream(file, std::ios::trunc)
      << R"({"type":"detections","stamp_ns":2,"detector":"lidar3d","model_iteration":0,"detections":[{"x":1,"y":2,"p":0.5,"cluster_id":3,"size":[1,1]}]})" "\n";
  EXPECT_EQ(validate(file, "bad2"), 1);
  EXPECT_NE(read_text(dir_ / "bad2.out").find(":1: detections/0/size: "), std::string::npos) << read_text(dir_ / "bad2.out");
}

}  // namespace
