// ROS1 bags as users meet them: a simulated recording exported as a bag that Debian's Python
// rosbag reads (types, md5 sums from the definitions, every packet's stamp and bytes), imported
// back into a recording that gives the same packets, the same odometry and byte-identical `motl
// run --deterministic` models; a bag written by Python's rosbag imported; bad bags refused with
// their path, topic and what was found.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "motl/core/depth_frame_codec.hpp"
#include "motl/core/laser_scan_codec.hpp"
#include "motl/core/revolution_codec.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "process_util.hpp"

namespace {

using namespace motl::test;
using nlohmann::json;

// Debian's ROS1 Python packages import under the system interpreter.
constexpr const char* kPython = "/usr/bin/python3";

class RosbagTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = make_temp_dir("motl-rosbag");
    ASSERT_FALSE(dir_.empty());
    ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml",
                   "--seed", "41", "--duration", "20", "--out", (dir_ / "rec").string(), "--quiet"},
                  "sim"),
              0)
        << read_text(dir_ / "sim.err");
  }
  static void TearDownTestSuite() {
    if (!failed_) fs::remove_all(dir_);
    else std::fprintf(stderr, "kept %s for inspection\n", dir_.c_str());
  }
  void TearDown() override { failed_ = failed_ || HasFailure(); }

  static int run(const std::vector<std::string>& args, const std::string& log) { return run_logged(args, dir_, log); }
  static std::string fixture() { return std::string(MOTL_SOURCE_DIR) + "/tests/integration/rosbag_fixture.py"; }
  static json describe(const fs::path& bag, const std::string& log) {
    EXPECT_EQ(run({kPython, fixture(), "describe", bag.string()}, log), 0) << read_text(dir_ / (log + ".err"));
    return json::parse(read_text(dir_ / (log + ".out")), nullptr, false);
  }

  // The data packets of a pcap: (stamp in µs, payload).
  static std::vector<std::pair<std::int64_t, std::string>> data_packets(const fs::path& pcap) {
    std::vector<std::pair<std::int64_t, std::string>> out;
    motl::PcapSource source(motl::PcapSourceOptions{pcap.string(), {2368}});
    motl::Datagram d;
    while (source.read(d, std::chrono::milliseconds(0)) == motl::ReadResult::kDatagram) {
      if (d.size != 1206) continue;
      out.emplace_back(d.host_stamp_ns / 1000, std::string(reinterpret_cast<const char*>(d.bytes.data()), d.size));
    }
    return out;
  }

  // A record file (laser_scans.bin, depth_frames.bin) through its core codec, every record's CRC
  // checked.
  template <typename Decode, typename Check, typename Crc>
  static auto read_records(const fs::path& path, Check check_header, Decode decode, Crc crc_of) {
    const std::string bytes = read_text(path);
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
    check_header(p, bytes.size());
    std::vector<decltype(decode(p, 0))> out;
    for (std::size_t at = 12; at + 4 <= bytes.size();) {
      std::uint32_t size = 0, crc = 0;
      std::memcpy(&size, p + at, 4);
      EXPECT_LE(at + 8 + size, bytes.size());
      if (at + 8 + size > bytes.size()) break;
      std::memcpy(&crc, p + at + 4 + size, 4);
      EXPECT_EQ(crc, crc_of(p + at + 4, size));
      out.push_back(decode(p + at + 4, size));
      at += 8 + size;
    }
    return out;
  }
  static std::vector<motl::LaserScan> read_laser_scans(const fs::path& path) {
    return read_records(path, motl::check_laser_scan_file_header, motl::decode_laser_scan, motl::laser_scan_record_crc);
  }
  static std::vector<motl::Revolution> read_revolutions(const fs::path& path) {
    return read_records(path, motl::check_revolution_file_header, motl::decode_revolution, motl::revolution_record_crc);
  }
  static std::vector<motl::DepthImage> read_depth_frames(const fs::path& path) {
    return read_records(path, motl::check_depth_frame_file_header, motl::decode_depth_frame, motl::depth_frame_record_crc);
  }

  static fs::path dir_;
  static bool failed_;
};

fs::path RosbagTest::dir_;
bool RosbagTest::failed_ = false;

TEST_F(RosbagTest, ARecordingAndItsBagGiveTheSamePacketsOdometryAndModels) {
  const fs::path bag = dir_ / "rec.bag";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "export", (dir_ / "rec").string(), "--out", bag.string()}, "export"), 0)
      << read_text(dir_ / "export.err");
  const auto original = data_packets(dir_ / "rec" / "vlp16.pcap");
  ASSERT_GT(original.size(), 10000u);

  // Debian's Python rosbag reads it: the types and md5 sums robots record, definitions that give
  // those md5 sums, every packet with its stamp.
  const json d = describe(bag, "describe");
  ASSERT_FALSE(d.is_discarded());
  const json& scans = d["topics"]["/velodyne_packets"];
  EXPECT_EQ(scans["type"], "velodyne_msgs/VelodyneScan");
  EXPECT_EQ(scans["md5"], "50804fc9533a0e579e6322c04ae70566");
  EXPECT_TRUE(scans["definition_gives_md5"].get<bool>());
  EXPECT_EQ(scans["messages"].get<std::size_t>(), (original.size() + 75) / 76);  // one scan per 76 packets
  const json& odom = d["topics"]["/odom"];
  EXPECT_EQ(odom["type"], "nav_msgs/Odometry");
  EXPECT_EQ(odom["md5"], "cd5e73d190d741a2f92e81eda573aca7");
  EXPECT_TRUE(odom["definition_gives_md5"].get<bool>());
  // The recording's Hokuyo scans as sensor_msgs/LaserScan, one a sweep.
  const json& laser = d["topics"]["/scan"];
  EXPECT_EQ(laser["type"], "sensor_msgs/LaserScan");
  EXPECT_EQ(laser["md5"], "90c7ef2dc6895d81024acba2ac42f369");
  EXPECT_TRUE(laser["definition_gives_md5"].get<bool>());
  EXPECT_GT(laser["messages"].get<int>(), 700);  // 40 Hz for 20 s, less the handshake
  ASSERT_FALSE(d["laser_scans"].empty());
  EXPECT_EQ(d["laser_scans"][0][4].get<int>(), 1081);  // the UTM-30LX's steps
  ASSERT_EQ(d["packets"].size(), original.size());
  for (std::size_t i = 0; i < original.size(); i += 997)
    EXPECT_EQ(d["packets"][i][0].get<std::int64_t>(), original[i].first * 1000) << i;

  // Back into a recording: the same data packets, stamp for stamp and byte for byte, the same
  // odometry file.
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--out", (dir_ / "imported").string(), "--quiet"},
                "import"),
            0)
      << read_text(dir_ / "import.err");
  EXPECT_NE(read_text(dir_ / "import.out").find("1000 odometry messages from /odom"), std::string::npos)
      << read_text(dir_ / "import.out");
  const auto imported = data_packets(dir_ / "imported" / "vlp16.pcap");
  ASSERT_EQ(imported.size(), original.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < original.size(); ++i) differ += imported[i] != original[i];
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(read_text(dir_ / "imported" / "odom.csv"), read_text(dir_ / "rec" / "odom.csv"));

  // The sensors' mounts as tf_static (base_link -> velodyne, laser), back as mounts.yaml.
  const json& tf = d["topics"]["/tf_static"];
  EXPECT_EQ(tf["type"], "tf2_msgs/TFMessage");
  EXPECT_EQ(tf["md5"], "94810edda583a504dfda3829e70d7eec");
  EXPECT_TRUE(tf["definition_gives_md5"].get<bool>());
  ASSERT_TRUE(d.contains("transforms"));
  ASSERT_EQ(d["transforms"].size(), 2u);
  EXPECT_EQ(d["transforms"][0][0], "base_link");
  EXPECT_EQ(d["transforms"][0][1], "velodyne");
  EXPECT_NEAR(d["transforms"][0][4].get<double>(), 0.85, 1e-12);  // atrium.yaml's VLP-16 height
  EXPECT_EQ(d["transforms"][1][1], "laser");
  EXPECT_NEAR(d["transforms"][1][4].get<double>(), 0.30, 1e-12);
  const std::string mounts = read_text(dir_ / "imported" / "mounts.yaml");
  EXPECT_NE(mounts.find("vlp16: {x_m: 0.10000000000000001, y_m: 0, z_m: 0.84999999999999998"), std::string::npos)
      << mounts;
  EXPECT_NE(mounts.find("hokuyo: {x_m: 0.25"), std::string::npos) << mounts;

  // The learning loop on the recording as a real capture has it (its packets, odometry and
  // scene for the mounts, no simulator truth) and on the bag (motl run --bag): the same models,
  // byte for byte.
  fs::create_directories(dir_ / "capture");
  fs::copy_file(dir_ / "rec" / "vlp16.pcap", dir_ / "capture" / "vlp16.pcap");
  fs::copy_file(dir_ / "rec" / "odom.csv", dir_ / "capture" / "odom.csv");
  fs::copy_file(dir_ / "rec" / "scene.yaml", dir_ / "capture" / "scene.yaml");
  for (const auto& [name, input] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"capture", {"--recording", (dir_ / "capture").string()}}, {"bag", {"--bag", bag.string()}}}) {
    std::vector<std::string> args = {MOTL_TOOL_PATH, "run"};
    args.insert(args.end(), input.begin(), input.end());
    for (const char* a : {"--deterministic", "--quiet", "--set", "learner.batch_positives=15", "--set",
                          "learner.batch_negatives=15", "--out"})
      args.emplace_back(a);
    args.push_back((dir_ / ("run-" + name)).string());
    ASSERT_EQ(run(args, "run-" + name), 0) << read_text(dir_ / ("run-" + name + ".err"));
  }
  std::size_t compared = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "run-capture")) {
    const std::string file = entry.path().filename().string();
    if (file == "timing.csv") continue;  // wall-clock training times
    EXPECT_EQ(read_text(entry.path()), read_text(dir_ / "run-bag" / file)) << file;
    compared += file.rfind("model-", 0) == 0;
  }
  EXPECT_GE(compared, 2u);  // at least two iterations learned
  EXPECT_TRUE(fs::exists(dir_ / "run-bag" / "bag-recording" / "vlp16.pcap"));

  // With the 2D LiDAR as teacher (--mode 3d+2d): the recording's hokuyo.scip, decoded as motld
  // would, against the bag's LaserScans of the same sweeps: the same leg detections.
  fs::copy_file(dir_ / "rec" / "hokuyo.scip", dir_ / "capture" / "hokuyo.scip");
  std::map<std::string, std::string> summaries;
  for (const auto& [name, input] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"capture-2d", {"--recording", (dir_ / "capture").string()}}, {"bag-2d", {"--bag", bag.string()}}}) {
    std::vector<std::string> args = {MOTL_TOOL_PATH, "run"};
    args.insert(args.end(), input.begin(), input.end());
    for (const char* a : {"--deterministic", "--quiet", "--mode", "3d+2d", "--out"}) args.emplace_back(a);
    args.push_back((dir_ / ("run-" + name)).string());
    ASSERT_EQ(run(args, "run-" + name), 0) << read_text(dir_ / ("run-" + name + ".err"));
    const std::string text = read_text(dir_ / ("run-" + name + ".out"));
    const std::size_t at = text.find("Hokuyo scans");
    ASSERT_NE(at, std::string::npos) << text;
    summaries[name] = text.substr(text.rfind('\n', at) + 1, text.find('\n', at) - text.rfind('\n', at) - 1);
  }
  EXPECT_EQ(summaries["capture-2d"], summaries["bag-2d"]);
  EXPECT_EQ(read_text(dir_ / "run-capture-2d" / "iterations.csv"), read_text(dir_ / "run-bag-2d" / "iterations.csv"));
}

// With the depth camera: a recording's xtion.oni (through OpenNI2's player) and its bag's depth
// Images with CameraInfo give the same frames, the same upper-body and leg detections and the
// same learning, in --mode all.
TEST_F(RosbagTest, ARecordingWithTheCameraAndItsBagGiveTheSameDetections) {
  const fs::path rec = dir_ / "rec-xtion";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml", "--seed",
                 "43", "--duration", "10", "--xtion", "--out", rec.string(), "--quiet"},
                "sim-xtion"),
            0)
      << read_text(dir_ / "sim-xtion.err");
  const fs::path bag = dir_ / "rec-xtion.bag";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "export", rec.string(), "--out", bag.string(), "--compression", "lz4", "--quiet"},
                "export-xtion"),
            0)
      << read_text(dir_ / "export-xtion.err");
  const json d = describe(bag, "describe-xtion");
  ASSERT_FALSE(d.is_discarded());
  for (const auto& [topic, type, md5] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"/camera/depth/image_raw", "sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743"},
           {"/camera/depth/camera_info", "sensor_msgs/CameraInfo", "c9a58c1b0b154e0e6da7578cb991d214"}}) {
    const json& t = d["topics"][topic];
    EXPECT_EQ(t["type"], type) << topic;
    EXPECT_EQ(t["md5"], md5) << topic;
    EXPECT_TRUE(t["definition_gives_md5"].get<bool>()) << topic;
    EXPECT_EQ(t["messages"].get<int>(), 300) << topic;  // 30 Hz for 10 s
  }
  ASSERT_EQ(d["images"].size(), 300u);
  EXPECT_EQ(d["images"][0][1], "16UC1");
  EXPECT_EQ(d["images"][0][2].get<int>(), 640);
  EXPECT_EQ(d["images"][0][3].get<int>(), 480);

  // The recording as a real capture has it (no simulator truth; the scene for the mounts) and the
  // bag (its mounts from tf_static, the camera's through its optical frame).
  const fs::path capture = dir_ / "capture-xtion";
  fs::create_directories(capture);
  for (const char* file : {"vlp16.pcap", "odom.csv", "hokuyo.scip", "xtion.oni", "xtion_frames.csv", "scene.yaml"})
    fs::copy_file(rec / file, capture / file);
  std::map<std::string, std::string> outputs;
  for (const auto& [name, input] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"capture-all", {"--recording", capture.string()}}, {"bag-all", {"--bag", bag.string()}}}) {
    std::vector<std::string> args = {MOTL_TOOL_PATH, "run"};
    args.insert(args.end(), input.begin(), input.end());
    for (const char* a : {"--deterministic", "--quiet", "--mode", "all", "--set", "learner.batch_positives=20", "--set",
                          "learner.batch_negatives=20", "--out"})
      args.emplace_back(a);
    args.push_back((dir_ / ("run-" + name)).string());
    ASSERT_EQ(run(args, "run-" + name), 0) << read_text(dir_ / ("run-" + name + ".err"));
    std::string text = read_text(dir_ / ("run-" + name + ".out"));
    const std::size_t wall = text.find(" s wall");
    ASSERT_NE(wall, std::string::npos) << text;
    text.erase(text.rfind(',', wall), wall - text.rfind(',', wall));  // the wall-clock time
    text = text.substr(0, text.find("iteration,samples,training_s"));  // and the training times
    outputs[name] = text;
  }
  const std::size_t frames_at = outputs["capture-all"].find(" Xtion depth frames, ");
  ASSERT_NE(frames_at, std::string::npos) << outputs["capture-all"];
  EXPECT_GE(std::stoi(outputs["capture-all"].substr(outputs["capture-all"].rfind(' ', frames_at - 1) + 1)), 290);
  EXPECT_EQ(outputs["capture-all"].find(" 0 upper-body detections"), std::string::npos) << outputs["capture-all"];
  EXPECT_EQ(outputs["capture-all"], outputs["bag-all"]);
  std::size_t compared = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "run-capture-all")) {
    const std::string file = entry.path().filename().string();
    if (file == "timing.csv") continue;
    EXPECT_EQ(read_text(entry.path()), read_text(dir_ / "run-bag-all" / file)) << file;
    compared += file.rfind("model-", 0) == 0;
  }
  EXPECT_GE(compared, 1u) << outputs["capture-all"];
  EXPECT_NE(read_text(dir_ / "run-bag-all" / "bag-recording" / "mounts.yaml").find("xtion: {x_m: 0.20000000000000001, y_m: 0, z_m: 1.5900000000000001, roll_rad: 0, pitch_rad: "),
            std::string::npos);
  // 640x480 frames at a fraction of their 600 KB (runs of holes coded once).
  EXPECT_LT(fs::file_size(dir_ / "run-bag-all" / "bag-recording" / "depth_frames.bin"), 300u * 200'000u);
}

// Bags that hold only points (sensor_msgs/PointCloud2), the documented path that skips the
// codec: every field read as the bag has it, and a recording exported as points learns as the
// packets do.
TEST_F(RosbagTest, ABagOfPointCloudsIsReadWithoutTheCodec) {
  const fs::path bag = dir_ / "points.bag";
  ASSERT_EQ(run({kPython, fixture(), "write-points", bag.string()}, "write-points"), 0)
      << read_text(dir_ / "write-points.err");
  const fs::path out = dir_ / "from-points";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--out", out.string(), "--quiet"}, "import-points"), 0)
      << read_text(dir_ / "import-points.err");
  EXPECT_NE(read_text(dir_ / "import-points.out").find("4 VLP-16 points in 2 revolutions (PointCloud2) from /velodyne_points"),
            std::string::npos)
      << read_text(dir_ / "import-points.out");
  EXPECT_FALSE(fs::exists(out / "vlp16.pcap"));
  const std::vector<motl::Revolution> revs = read_revolutions(out / "revolutions.bin");
  ASSERT_EQ(revs.size(), 2u);
  // The first: the NaN and the origin point skipped; intensity, ring and time as given.
  ASSERT_EQ(revs[0].points.size(), 2u);
  const motl::LidarPoint& a = revs[0].points[0];
  EXPECT_EQ(a.x_m, 1.0f);
  EXPECT_EQ(a.y_m, 2.0f);
  EXPECT_EQ(a.z_m, -0.5f);
  EXPECT_EQ(a.intensity, 17);
  EXPECT_EQ(a.ring, 3);
  EXPECT_EQ(a.laser, 6);
  EXPECT_NEAR(a.distance_m, std::sqrt(5.25), 1e-6);
  EXPECT_NEAR(a.azimuth_deg, 360.0 - std::atan2(2.0, 1.0) * 180.0 / M_PI, 1e-4);  // clockwise from x
  const motl::LidarPoint& b = revs[0].points[1];
  EXPECT_EQ(b.intensity, 255);  // 300 clamped
  EXPECT_EQ(b.ring, 15);
  EXPECT_EQ(b.laser, 15);
  EXPECT_EQ(revs[0].start_ns, 1'700'000'000'000'000'000LL);
  EXPECT_NEAR(static_cast<double>(revs[0].end_ns - revs[0].start_ns), 50e6, 10.0);  // time 0.05 s
  // The second: big-endian FLOAT64 with padding; rings from the elevations; the header's stamp.
  ASSERT_EQ(revs[1].points.size(), 2u);
  EXPECT_EQ(revs[1].points[0].x_m, 10.0f);
  EXPECT_EQ(revs[1].points[0].ring, 8);
  EXPECT_EQ(revs[1].points[1].y_m, -4.0f);
  EXPECT_EQ(revs[1].points[1].ring, 0);
  EXPECT_EQ(revs[1].start_ns, 1'700'000'000'100'000'000LL);
  EXPECT_EQ(revs[1].end_ns, revs[1].start_ns);

  // A simulated recording exported as points (as velodyne_pointcloud publishes them) and read
  // back: the same revolutions as the packets give, point for point, and the same learning.
  const fs::path rec = dir_ / "rec-points";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/atrium.yaml", "--seed",
                 "45", "--duration", "12", "--out", rec.string(), "--quiet"},
                "sim-points"),
            0);
  const fs::path points_bag = dir_ / "rec-points.bag";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "export", rec.string(), "--as-points", "--compression", "lz4", "--out",
                 points_bag.string(), "--quiet"},
                "export-points"),
            0)
      << read_text(dir_ / "export-points.err");
  const json d = describe(points_bag, "describe-points");
  EXPECT_EQ(d["topics"]["/velodyne_points"]["type"], "sensor_msgs/PointCloud2");
  EXPECT_EQ(d["topics"]["/velodyne_points"]["md5"], "1158d486dd51d683ce2f1be655c3c181");
  EXPECT_TRUE(d["topics"]["/velodyne_points"]["definition_gives_md5"].get<bool>());
  EXPECT_FALSE(d["topics"].contains("/velodyne_packets"));
  std::map<std::string, std::string> firsts;
  for (const auto& [name, input] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"packets", {"--recording", rec.string()}}, {"points", {"--bag", points_bag.string()}}}) {
    std::vector<std::string> args = {MOTL_TOOL_PATH, "run"};
    args.insert(args.end(), input.begin(), input.end());
    for (const char* arg : {"--deterministic", "--quiet", "--set", "learner.batch_positives=30", "--set",
                            "learner.batch_negatives=30", "--out"})
      args.emplace_back(arg);
    args.push_back((dir_ / ("run-" + name)).string());
    ASSERT_EQ(run(args, "run-" + name), 0) << read_text(dir_ / ("run-" + name + ".err"));
    const std::string text = read_text(dir_ / ("run-" + name + ".out"));
    firsts[name] = text.substr(0, text.find(" iterations,"));  // revolutions, trajectories, samples
  }
  EXPECT_EQ(firsts["packets"], firsts["points"]);
  EXPECT_NE(firsts["points"].find("120 revolutions"), std::string::npos) << firsts["points"];
  // Point for point against the codec's revolutions of the same packets (distances recomputed
  // from x, y, z; stamps through float32 seconds).
  const std::vector<motl::Revolution> imported = read_revolutions(dir_ / "run-points" / "bag-recording" / "revolutions.bin");
  ASSERT_EQ(imported.size(), 120u);
  motl::Revolution decoded;
  {
    motl::PcapSource source(motl::PcapSourceOptions{(rec / "vlp16.pcap").string(), {2368}});
    motl::vlp16::Stream stream;
    std::vector<motl::Revolution> completed;
    motl::Datagram dgram;
    while (completed.size() < 60 && source.read(dgram, std::chrono::milliseconds(0)) == motl::ReadResult::kDatagram)
      stream.add(dgram, completed);
    ASSERT_GE(completed.size(), 60u);
    decoded = completed[59];
  }
  const motl::Revolution& mine = imported[59];
  ASSERT_EQ(mine.points.size(), decoded.points.size());
  EXPECT_EQ(mine.start_ns, decoded.start_ns);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < mine.points.size(); ++i) {
    const motl::LidarPoint &p = mine.points[i], &q = decoded.points[i];
    differ += p.x_m != q.x_m || p.y_m != q.y_m || p.z_m != q.z_m || p.intensity != q.intensity || p.ring != q.ring ||
              p.laser != q.laser || std::abs(p.distance_m - q.distance_m) > 1e-4f ||
              std::abs(static_cast<double>(p.stamp_ns - q.stamp_ns)) > 20.0;
  }
  EXPECT_EQ(differ, 0u);
}

// results.csv as rows of fields.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> fields;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    rows.push_back(fields);
  }
  return rows;
}

// The paper's protocol on real data: learn from a bag, test on another bag's annotated frames.
// With annotations made from a simulated test recording's truth, every score is the one the
// truth gives; from bags, the same online scores (the bags carry no truth: no wrong-label counts,
// no offline baseline).
TEST_F(RosbagTest, AnEvaluationFromBagsOnAnnotatedFramesScoresAsTheTruthDoes) {
  const fs::path test = dir_ / "test-hall";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "sim", "--scene", std::string(MOTL_SOURCE_DIR) + "/config/scenes/hall.yaml", "--seed",
                 "44", "--duration", "15", "--out", test.string(), "--quiet"},
                "sim-hall"),
            0)
      << read_text(dir_ / "sim-hall.err");
  const fs::path annotations = dir_ / "test-hall.jsonl";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "annotate", "truth", "--recording", test.string(), "--frames", "30", "--out",
                 annotations.string()},
                "annotate-truth"),
            0)
      << read_text(dir_ / "annotate-truth.err");
  for (const auto& [name, recording] : {std::pair<std::string, fs::path>{"rec-eval", dir_ / "rec"},
                                        std::pair<std::string, fs::path>{"test-eval", test}}) {
    ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "export", recording.string(), "--out", (dir_ / (name + ".bag")).string()},
                  "export-" + name),
              0)
        << read_text(dir_ / ("export-" + name + ".err"));
  }
  const std::vector<std::string> common = {"--iterations", "2", "--set", "learner.batch_positives=15", "--set",
                                           "learner.batch_negatives=15", "--baseline-samples", "300", "--quiet"};
  std::map<std::string, std::vector<std::vector<std::string>>> results;
  for (const auto& [name, input] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"truth", {"--train", (dir_ / "rec").string(), "--test", test.string(), "--test-frames", "30"}},
           {"annotated", {"--train", (dir_ / "rec").string(), "--test", test.string(), "--test-annotations",
                          annotations.string()}},
           {"bags", {"--train-bag", (dir_ / "rec-eval.bag").string(), "--test-bag", (dir_ / "test-eval.bag").string(),
                     "--test-annotations", annotations.string()}}}) {
    std::vector<std::string> args = {MOTL_TOOL_PATH, "eval"};
    args.insert(args.end(), input.begin(), input.end());
    args.insert(args.end(), common.begin(), common.end());
    args.push_back("--out");
    args.push_back((dir_ / ("eval-" + name)).string());
    ASSERT_EQ(run(args, "eval-" + name), 0) << read_text(dir_ / ("eval-" + name + ".err"));
    results[name] = csv_rows(read_text(dir_ / ("eval-" + name) / "results.csv"));
  }
  // The strict box's scores are the truth's exactly (an annotated box is the box of the person's
  // returns); the surviving box holds every surviving return inside the annotated box, a
  // neighbour's arm included, so its scores are close, not equal.
  const auto same = [](const std::vector<std::string>& got, const std::vector<std::string>& want, bool with_labels) {
    ASSERT_EQ(got.size(), want.size());
    for (const std::size_t c : {0, 1, 2, 3, 4, 7, 8, 11}) EXPECT_EQ(got[c], want[c]) << got[0] << " " << got[2] << ", column " << c;
    for (const std::size_t c : {9, 10}) EXPECT_NEAR(std::stod(got[c]), std::stod(want[c]), 0.005) << c;
    if (with_labels) EXPECT_EQ(got[5], want[5]);
    else EXPECT_EQ(got[5], "0");  // no truth, no wrong-label count
  };
  ASSERT_EQ(results["truth"].size(), 6u) << read_text(dir_ / "eval-truth" / "results.csv");  // header, 2 online, 2 offline, ceiling
  ASSERT_EQ(results["annotated"].size(), 6u);
  for (std::size_t r = 1; r < 6; ++r) same(results["annotated"][r], results["truth"][r], true);
  // From the bags: the online rows and the ceiling.
  std::vector<std::vector<std::string>> expected;
  for (const auto& row : results["truth"])
    if (row[0] != "offline") expected.push_back(row);
  const auto& bags = results["bags"];
  ASSERT_EQ(bags.size(), expected.size()) << read_text(dir_ / "eval-bags" / "results.csv");
  for (std::size_t r = 1; r < bags.size(); ++r) same(bags[r], expected[r], false);
  EXPECT_NE(read_text(dir_ / "eval-annotated" / "results.md").find(" annotated in " + annotations.string()),
            std::string::npos);
  EXPECT_NE(read_text(dir_ / "eval-bags" / "results.md").find("No offline baseline: the training recording has no "
                                                              "ground truth"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "eval-bags" / "pr_offline.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "eval-bags" / "train-recording" / "mounts.yaml"));

  // A test bag needs its annotations.
  EXPECT_NE(run({MOTL_TOOL_PATH, "eval", "--train", (dir_ / "rec").string(), "--test-bag",
                 (dir_ / "test-eval.bag").string(), "--out", (dir_ / "eval-none").string()},
                "eval-none"),
            0);
  EXPECT_NE(read_text(dir_ / "eval-none.err").find("give its --test-annotations"), std::string::npos)
      << read_text(dir_ / "eval-none.err");
}

// Uncompressed and with the chunk compressions ROS writes (bz2, lz4).
class RosbagCompressionTest : public RosbagTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(RosbagCompressionTest, ABagWrittenByPythonsRosbagIsImported) {
  const std::string c = GetParam();
  const fs::path bag = dir_ / ("python-" + c + ".bag");
  ASSERT_EQ(run({kPython, fixture(), "write", bag.string(), c}, "write-" + c), 0) << read_text(dir_ / ("write-" + c + ".err"));
  const json d = describe(bag, "describe-python-" + c);
  ASSERT_FALSE(d.is_discarded());
  const fs::path out = dir_ / ("from-python-" + c);
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--out", out.string(), "--quiet"}, "import-" + c), 0)
      << read_text(dir_ / ("import-" + c + ".err"));
  // Every packet: its stamp (µs in the pcap) and its bytes (the fixture's pattern).
  const auto packets = data_packets(out / "vlp16.pcap");
  ASSERT_EQ(packets.size(), 12u);
  for (std::size_t n = 0; n < packets.size(); ++n) {
    EXPECT_EQ(packets[n].first * 1000, d["packets"][n][0].get<std::int64_t>()) << n;
    bool pattern = true;
    for (std::size_t k = 0; k < 1206; ++k)
      pattern = pattern && static_cast<unsigned char>(packets[n].second[k]) == (n * 7 + k) % 256;
    EXPECT_TRUE(pattern) << n;
  }
  // Laser scans: geometry, times and ranges; a range that is no measurement (NaN, inf, outside
  // range_min..range_max) is NaN.
  {
    const std::string bytes = read_text(out / "laser_scans.bin");
    ASSERT_GE(bytes.size(), 12u);
    EXPECT_EQ(bytes.substr(0, 8), "MOTLLSC1");
    const std::vector<motl::LaserScan> scans = read_laser_scans(out / "laser_scans.bin");
    ASSERT_EQ(scans.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      const motl::LaserScan& s = scans[static_cast<std::size_t>(k)];
      EXPECT_EQ(s.first_step_ns, 1'700'000'000'000'000'000LL + k * 5'000'000LL);
      EXPECT_EQ(s.step_period_ns, 100'000);
      EXPECT_NEAR(s.first_angle_rad, -0.5, 1e-7);
      EXPECT_NEAR(s.angle_increment_rad, 0.25, 1e-7);
      ASSERT_EQ(s.range_m.size(), 5u);
      EXPECT_FLOAT_EQ(s.range_m[0], 1.0f + static_cast<float>(k));
      for (std::size_t i = 1; i < 5; ++i) EXPECT_TRUE(std::isnan(s.range_m[i])) << i;
      ASSERT_EQ(s.intensity.size(), 5u);
      EXPECT_FLOAT_EQ(s.intensity[0], 100.0f);
    }
  }
  // Depth images: 16UC1 with row padding and big-endian, 32FC1 in metres (not finite, not
  // positive, under 0.5 mm or beyond 65.535 m: no data), each with the intrinsics of the latest
  // CameraInfo at or before it.
  {
    const std::vector<motl::DepthImage> frames = read_depth_frames(out / "depth_frames.bin");
    ASSERT_EQ(frames.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      const motl::DepthImage& f = frames[k];
      EXPECT_EQ(f.stamp_ns, 1'700'000'000'010'000'000LL + static_cast<long long>(k) * 40'000'000LL) << k;
      EXPECT_EQ(f.sequence, k);
      ASSERT_EQ(f.width, 4);
      ASSERT_EQ(f.height, 3);
      const double fx = k == 0 ? 500.0 : 510.0;
      EXPECT_EQ(f.intrinsics.fx, fx) << k;
      EXPECT_EQ(f.intrinsics.fy, fx + 1.0) << k;
      EXPECT_EQ(f.intrinsics.cx, 1.5);
      EXPECT_EQ(f.intrinsics.cy, 1.25);
      if (k < 2) {
        for (int v = 0; v < 3; ++v)
          for (int u = 0; u < 4; ++u) EXPECT_EQ(f.at(u, v), 1000 * (v + 1) + u) << k << " " << u << "," << v;
      } else {
        const std::vector<std::uint16_t> mm = {1500, 0, 0, 0, 0, 0, 0, 2001, 3250, 800, 65535, 1000};
        EXPECT_EQ(f.depth_mm, mm);
      }
    }
    ASSERT_TRUE(d.contains("images"));
    EXPECT_EQ(d["images"].size(), 3u);
  }
  // Mounts from tf_static: the VLP-16 through a chain of two transforms, the camera's body from
  // its optical frame.
  {
    std::ifstream in(out / "mounts.yaml");
    std::map<std::string, std::vector<double>> mounts;
    for (std::string line; std::getline(in, line);) {
      char name[16] = {};
      double v[6];
      if (std::sscanf(line.c_str(), "%15[a-z0-9]: {x_m: %lf, y_m: %lf, z_m: %lf, roll_rad: %lf, pitch_rad: %lf, yaw_rad: %lf}",
                      name, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) == 7)
        mounts[name] = std::vector<double>(v, v + 6);
    }
    ASSERT_EQ(mounts.count("vlp16"), 1u) << read_text(out / "mounts.yaml");
    ASSERT_EQ(mounts.count("xtion"), 1u) << read_text(out / "mounts.yaml");
    EXPECT_EQ(mounts.count("hokuyo"), 0u);  // the bag has no transform for "laser"
    const std::vector<double> vlp16 = {0.1, 0.0, 0.85, 0.0, 0.0, M_PI / 2};
    const std::vector<double> xtion = {0.2, 0.0, 1.5, 0.0, 0.2, 0.0};
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_NEAR(mounts["vlp16"][i], vlp16[i], 1e-9) << i;
      EXPECT_NEAR(mounts["xtion"][i], xtion[i], 1e-9) << i;
    }
  }
  // Odometry: stamps, positions, the yaw from the quaternion, the twist as robot-frame velocities.
  std::ifstream csv(out / "odom.csv");
  std::string line;
  std::getline(csv, line);  // header
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(std::getline(csv, line)) << k;
    long long stamp = 0;
    double x = 0, y = 0, yaw = 0, forward = 0, left = 0, yaw_rate = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%lf", &stamp, &x, &y, &yaw, &forward, &left, &yaw_rate),
              7)
        << line;
    EXPECT_EQ(stamp, 1'700'000'000'000'000'000LL + k * 2'000'000LL);
    EXPECT_NEAR(x, 0.5 * k, 1e-6);
    EXPECT_NEAR(y, -0.25 * k, 1e-6);
    EXPECT_NEAR(yaw, 0.1 * k, 1e-6);
    EXPECT_NEAR(forward, 0.3, 1e-6);
    EXPECT_NEAR(yaw_rate, 0.05, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Chunks, RosbagCompressionTest, ::testing::Values("none", "bz2", "lz4"));

// A UDP socket on an ephemeral loopback port.
struct Receiver {
  int fd = -1;
  std::uint16_t port = 0;
  Receiver() {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
    timeval tv{0, 200 * 1000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Receiver() { ::close(fd); }
  std::vector<std::string> drain() {
    std::vector<std::string> out;
    char buffer[2048];
    for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) out.emplace_back(buffer, static_cast<std::size_t>(n));
    return out;
  }
};

// A bag without nav_msgs/Odometry: the base's odom -> base_link on /tf, velocities from the
// poses.
TEST_F(RosbagTest, OdometryComesFromTfWhenTheBagHasNoOdometryTopic) {
  const fs::path bag = dir_ / "tf-odometry.bag";
  ASSERT_EQ(run({kPython, fixture(), "write-tf-odometry", bag.string()}, "write-tf-odometry"), 0)
      << read_text(dir_ / "write-tf-odometry.err");
  const fs::path out = dir_ / "from-tf-odometry";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--out", out.string(), "--quiet"}, "import-tf"), 0)
      << read_text(dir_ / "import-tf.err");
  EXPECT_NE(read_text(dir_ / "import-tf.out").find("5 odometry messages from /tf (odom -> base_link)"), std::string::npos)
      << read_text(dir_ / "import-tf.out");
  std::ifstream csv(out / "odom.csv");
  std::string line;
  std::getline(csv, line);
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(std::getline(csv, line)) << k;
    long long stamp = 0;
    double x = 0, y = 0, yaw = 0, forward = 0, left = 0, yaw_rate = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%lf", &stamp, &x, &y, &yaw, &forward, &left, &yaw_rate), 7);
    EXPECT_EQ(stamp, 1'700'000'000'000'000'000LL + k * 2'000'000LL);
    EXPECT_NEAR(x, 0.002 * k, 1e-9);
    EXPECT_NEAR(yaw, 0.001 * k, 1e-7);
    if (k > 0) {
      EXPECT_NEAR(forward, 1.0, 1e-3) << k;  // 2 mm in 2 ms
      EXPECT_NEAR(yaw_rate, 0.5, 1e-3) << k;
    }
  }
}

// Messages whose header stamps go back are kept in bag order and counted, the import says so, and
// the learning loop takes them without failing.
TEST_F(RosbagTest, MessagesStampedOutOfOrderAreCountedAndTaken) {
  const fs::path bag = dir_ / "shuffled.bag";
  ASSERT_EQ(run({kPython, fixture(), "write-shuffled", bag.string()}, "write-shuffled"), 0)
      << read_text(dir_ / "write-shuffled.err");
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--out", (dir_ / "shuffled").string(), "--quiet"},
                "import-shuffled"),
            0)
      << read_text(dir_ / "import-shuffled.err");
  EXPECT_NE(read_text(dir_ / "import-shuffled.out")
                .find("stamped earlier than the message before them: 4 VLP-16 packets, 1 laser scans"),
            std::string::npos)
      << read_text(dir_ / "import-shuffled.out");
  EXPECT_EQ(data_packets(dir_ / "shuffled" / "vlp16.pcap").size(), 12u);  // all kept
  EXPECT_EQ(read_laser_scans(dir_ / "shuffled" / "laser_scans.bin").size(), 2u);
  EXPECT_EQ(run({MOTL_TOOL_PATH, "run", "--bag", bag.string(), "--mode", "3d+2d", "--deterministic", "--quiet", "--out",
                 (dir_ / "run-shuffled").string()},
                "run-shuffled"),
            0)
      << read_text(dir_ / "run-shuffled.err");
  // In order: nothing said.
  ASSERT_EQ(run({kPython, fixture(), "write", (dir_ / "ordered.bag").string()}, "write-ordered"), 0);
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", (dir_ / "ordered.bag").string(), "--out", (dir_ / "ordered").string(),
                 "--quiet"},
                "import-ordered"),
            0);
  EXPECT_EQ(read_text(dir_ / "import-ordered.out").find("stamped earlier"), std::string::npos);
}

// Topic names from the configuration (bag.*_topic, --config or --set), the command line winning.
TEST_F(RosbagTest, TopicsComeFromTheConfiguration) {
  const fs::path bag = dir_ / "base-scan.bag";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "export", (dir_ / "rec").string(), "--out", bag.string(), "--scan-topic",
                 "/base_scan", "--quiet"},
                "export-base-scan"),
            0)
      << read_text(dir_ / "export-base-scan.err");
  // The default /scan is not in this bag: no laser scans, no error.
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--out", (dir_ / "default-topics").string(), "--quiet"},
                "import-default"),
            0);
  EXPECT_FALSE(fs::exists(dir_ / "default-topics" / "laser_scans.bin"));
  // Configured: imported.
  const fs::path config = dir_ / "topics.yaml";
  std::ofstream(config) << "bag:\n  scan_topic: /base_scan\n";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--config", config.string(), "--out",
                 (dir_ / "configured").string(), "--quiet"},
                "import-configured"),
            0)
      << read_text(dir_ / "import-configured.err");
  EXPECT_NE(read_text(dir_ / "import-configured.out").find("laser scans from /base_scan"), std::string::npos)
      << read_text(dir_ / "import-configured.out");
  EXPECT_GT(read_laser_scans(dir_ / "configured" / "laser_scans.bin").size(), 700u);
  // Configured but absent: an error, as when named on the command line.
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--set", "bag.depth_topic=/camera/depth/image",
                 "--out", (dir_ / "configured-absent").string()},
                "import-absent"),
            1);
  EXPECT_NE(read_text(dir_ / "import-absent.err").find("no topic /camera/depth/image"), std::string::npos)
      << read_text(dir_ / "import-absent.err");
  // The command line wins over the configuration.
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--config", config.string(), "--scan-topic", "/base_scan",
                 "--set", "bag.scan_topic=/nowhere", "--out", (dir_ / "cli-wins").string(), "--quiet"},
                "import-cli"),
            0)
      << read_text(dir_ / "import-cli.err");
  // A topic that is not one: refused as a configuration error.
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bag.string(), "--set", "bag.scan_topic=scan", "--out",
                 (dir_ / "bad-topic").string()},
                "import-bad-topic"),
            2);
  EXPECT_NE(read_text(dir_ / "import-bad-topic.err").find("bag.scan_topic"), std::string::npos)
      << read_text(dir_ / "import-bad-topic.err");
}

// `motl replay --bag`: the bag's packets as live UDP, its odometry as MOTL's odometry datagrams.
TEST_F(RosbagTest, ABagIsReplayedAsLiveUdp) {
  const fs::path bag = dir_ / "replay.bag";
  ASSERT_EQ(run({kPython, fixture(), "write", bag.string()}, "write-replay"), 0) << read_text(dir_ / "write-replay.err");
  Receiver data, odometry, position;
  // The position port explicitly: an ephemeral data port + 5940 (the default) may not be a port.
  ASSERT_EQ(run({MOTL_TOOL_PATH, "replay", "--bag", bag.string(), "--to", "127.0.0.1:" + std::to_string(data.port),
                 "--position-port", std::to_string(position.port), "--odom-port", std::to_string(odometry.port),
                 "--quiet"},
                "replay-bag"),
            0)
      << read_text(dir_ / "replay-bag.err");
  const std::vector<std::string> packets = data.drain();
  ASSERT_EQ(packets.size(), 12u) << read_text(dir_ / "replay-bag.out");
  for (std::size_t n = 0; n < packets.size(); ++n) {
    ASSERT_EQ(packets[n].size(), 1206u);
    EXPECT_EQ(static_cast<unsigned char>(packets[n][100]), (n * 7 + 100) % 256) << n;
  }
  EXPECT_EQ(odometry.drain().size(), 5u);
  EXPECT_NE(read_text(dir_ / "replay-bag.out").find("sent 12 datagrams"), std::string::npos)
      << read_text(dir_ / "replay-bag.out");
}

TEST_F(RosbagTest, BadBagsAreRefusedWithWhatIsWrong) {
  // Not a bag at all.
  const fs::path garbage = dir_ / "garbage.bag";
  std::ofstream(garbage) << "#ROSBAG V2.0\nthis is not a bag\n";
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", garbage.string(), "--out", (dir_ / "bad1").string()}, "bad1"), 1);
  EXPECT_NE(read_text(dir_ / "bad1.err").find(garbage.string() + ": cannot read as a ROS1 bag"), std::string::npos)
      << read_text(dir_ / "bad1.err");

  // Truncated: the second half of an exported bag lost (its index with it).
  const fs::path whole = dir_ / "whole.bag";
  ASSERT_EQ(run({MOTL_TOOL_PATH, "bag", "export", (dir_ / "rec").string(), "--out", whole.string()}, "export-whole"), 0);
  const std::string bytes = read_text(whole);
  const fs::path truncated = dir_ / "truncated.bag";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", truncated.string(), "--out", (dir_ / "bad2").string()}, "bad2"), 1);
  EXPECT_NE(read_text(dir_ / "bad2.err").find(truncated.string()), std::string::npos) << read_text(dir_ / "bad2.err");

  // The VLP-16 topic holds another type.
  const fs::path wrong = dir_ / "wrong-type.bag";
  ASSERT_EQ(run({kPython, fixture(), "write-wrong-type", wrong.string()}, "write-wrong"), 0)
      << read_text(dir_ / "write-wrong.err");
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", wrong.string(), "--out", (dir_ / "bad3").string()}, "bad3"), 1);
  EXPECT_NE(read_text(dir_ / "bad3.err")
                .find("topic /velodyne_packets is std_msgs/String, expected velodyne_msgs/VelodyneScan"),
            std::string::npos)
      << read_text(dir_ / "bad3.err");
  EXPECT_FALSE(fs::exists(dir_ / "bad3" / "vlp16.pcap"));  // checked before anything was written

  // A topic the bag does not have: the error lists what it has.
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", whole.string(), "--out", (dir_ / "bad4").string(), "--vlp16-topic",
                 "/points_raw"},
                "bad4"),
            1);
  EXPECT_NE(read_text(dir_ / "bad4.err").find("no topic /points_raw (the bag has /odom (nav_msgs/Odometry)"),
            std::string::npos)
      << read_text(dir_ / "bad4.err");
  // Nor an odometry topic named explicitly.
  EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", whole.string(), "--out", (dir_ / "bad5").string(), "--odom-topic",
                 "/base/odom"},
                "bad5"),
            1);
  EXPECT_NE(read_text(dir_ / "bad5.err").find("no topic /base/odom"), std::string::npos) << read_text(dir_ / "bad5.err");
  EXPECT_FALSE(fs::exists(dir_ / "bad5" / "vlp16.pcap"));  // checked before anything was written

  // Depth images MOTL cannot use: each refused with the bag, the topic, the message and why, and
  // nothing of the half-read bag left behind.
  for (const auto& [kind, expected] : std::vector<std::pair<std::string, std::string>>{
           {"rgb8", "topic /camera/depth/image_raw, message 0 (bag time 1700000000010000000 ns): a depth image in rgb8"},
           {"no-info", "no topic /camera/depth/camera_info"},
           {"size", "message 0 (bag time 1700000000010000000 ns): a 4x3 image with a 8x3 CameraInfo"}}) {
    const fs::path bad = dir_ / ("depth-" + kind + ".bag");
    ASSERT_EQ(run({kPython, fixture(), "write-bad-depth", bad.string(), kind}, "write-depth-" + kind), 0)
        << read_text(dir_ / ("write-depth-" + kind + ".err"));
    const fs::path out = dir_ / ("bad-depth-" + kind);
    EXPECT_EQ(run({MOTL_TOOL_PATH, "bag", "import", bad.string(), "--out", out.string()}, "bad-depth-" + kind), 1);
    const std::string err = read_text(dir_ / ("bad-depth-" + kind + ".err"));
    EXPECT_NE(err.find(bad.string() + ": "), std::string::npos) << err;
    EXPECT_NE(err.find(expected), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out / "vlp16.pcap")) << kind;
    EXPECT_FALSE(fs::exists(out / "depth_frames.bin")) << kind;
  }
}

}  // namespace
