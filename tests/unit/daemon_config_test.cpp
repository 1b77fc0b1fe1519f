#include "motl/daemon/config.hpp"
#include "motl/daemon/perception_config.hpp"

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace motl::daemon {
namespace {

// The message of the ConfigError that `f` throws, or "" when it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DaemonConfigTest, HokuyoAddressesAndScanParametersAreChecked) {
  const DaemonConfig c = parse_config("hokuyo:\n  enabled: true\n  address: tcp:192.168.0.10:10940\n", "t.yaml");
  EXPECT_TRUE(c.hokuyo.enabled);
  EXPECT_EQ(c.hokuyo.address, "tcp:192.168.0.10:10940");
  EXPECT_EQ(parse_config("", "t.yaml").hokuyo.address, "serial:/dev/ttyACM0");
  EXPECT_NE(error_of([] { parse_config("hokuyo:\n  address: /dev/ttyACM0\n", "t.yaml"); }).find("hokuyo.address"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("hokuyo:\n  address: tcp:host:0\n", "t.yaml"); }).find("1..65535"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("hokuyo:\n  address: tcp::10940\n", "t.yaml"); }).find("tcp:HOST:PORT"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("hokuyo:\n  last_step: 1081\n", "t.yaml"); }).find("hokuyo.last_step"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("hokuyo:\n  first_step: 600\n  last_step: 500\n", "t.yaml"); })
                .find("must not be before hokuyo.first_step"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("hokuyo:\n  skip: 10\n", "t.yaml"); }).find("hokuyo.skip"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("legs:\n  pair_separation_m: 0\n", "t.yaml"); }).find("legs.pair_separation_m"),
            std::string::npos);
}

TEST(DaemonConfigTest, EmptyInputGivesTheDefaults) {
  const DaemonConfig c = parse_config("", "test.yaml");
  EXPECT_EQ(c.vlp16.bind_address, "0.0.0.0");
  EXPECT_EQ(c.vlp16.port, 2368);
  EXPECT_EQ(c.vlp16.position_port, 8308);
  EXPECT_EQ(c.vlp16.multicast_group, "");
  EXPECT_EQ(c.vlp16.sender, "");
  EXPECT_EQ(c.vlp16.rcvbuf_bytes, 4 * 1024 * 1024);
  EXPECT_EQ(c.vlp16.queue_capacity, 4096u);
  EXPECT_DOUBLE_EQ(c.vlp16.cut_azimuth_deg, 180.0);
  EXPECT_EQ(c.status.bind_address, "127.0.0.1");
  EXPECT_EQ(c.status.port, 9468);
  EXPECT_DOUBLE_EQ(c.status.log_interval_s, 5.0);
  EXPECT_EQ(c.log.level, "info");
  EXPECT_EQ(c.state_dir, "/var/lib/motl");
}

TEST(DaemonConfigTest, LoadsWithoutAFile) {
  const DaemonConfig c = load_config(std::nullopt, {"status.port=0"});
  EXPECT_EQ(c.status.port, 0);
  EXPECT_EQ(c.vlp16.port, 2368);
}

TEST(DaemonConfigTest, TheShippedConfigFileLoadsAsTheDefaults) {
  const DaemonConfig c = load_config(std::string(MOTL_SOURCE_DIR) + "/config/motld.yaml", {});
  EXPECT_EQ(to_yaml(c), to_yaml(DaemonConfig{}));
}

// Every commented-out "key: value" line of the shipped file shows that key's built-in default:
// with all of them uncommented, the file still loads as the defaults.
TEST(DaemonConfigTest, TheShippedConfigFileCommentsShowTheDefaults) {
  std::istringstream in(read_file(std::string(MOTL_SOURCE_DIR) + "/config/motld.yaml"));
  const std::regex key_line(R"(^(\s*)# ([a-z0-9_]+: .*)$)");
  std::string line, uncommented;
  std::size_t keys = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, key_line)) {
      uncommented += m.str(1) + m.str(2) + "\n";
      ++keys;
    } else {
      uncommented += line + "\n";
    }
  }
  EXPECT_GT(keys, 50u);
  EXPECT_EQ(to_yaml(parse_config(uncommented, "motld.yaml, uncommented")), to_yaml(DaemonConfig{}));
}

TEST(DaemonConfigTest, FileValuesOverrideDefaultsAndKeepTheRest) {
  const DaemonConfig c = parse_config(
      "vlp16:\n  port: 2369\n  sender: 192.168.1.201\n  cut_azimuth_deg: 90.5\n"
      "status:\n  log_interval_s: 1\nlog:\n  level: debug\n",
      "test.yaml");
  EXPECT_EQ(c.vlp16.port, 2369);
  EXPECT_EQ(c.vlp16.sender, "192.168.1.201");
  EXPECT_DOUBLE_EQ(c.vlp16.cut_azimuth_deg, 90.5);
  EXPECT_DOUBLE_EQ(c.status.log_interval_s, 1.0);
  EXPECT_EQ(c.log.level, "debug");
  EXPECT_EQ(c.vlp16.position_port, 8308);
  EXPECT_EQ(c.status.port, 9468);
}

TEST(DaemonConfigTest, SetOverridesWinOverTheFile) {
  const DaemonConfig c = parse_config("vlp16:\n  port: 2369\n", "test.yaml",
                                      {"vlp16.port=0", "status.port=8080", "vlp16.multicast_group=239.255.0.1",
                                       "state_dir=/srv/motl"});
  EXPECT_EQ(c.vlp16.port, 0);
  EXPECT_EQ(c.status.port, 8080);
  EXPECT_EQ(c.vlp16.multicast_group, "239.255.0.1");
  EXPECT_EQ(c.state_dir, "/srv/motl");
}

TEST(DaemonConfigTest, ThePositiveFrameRulesReachTheLabelGenerator) {
  const HumanExpertOptions defaults = perception_options(parse_config("", "test.yaml")).tracking.labels.human;
  EXPECT_EQ(defaults.positives_min_side_m, 0.2);
  EXPECT_TRUE(defaults.positives_off_static_map);
  EXPECT_EQ(defaults.positives_min_thickness_m, 0.03);
  EXPECT_FALSE(defaults.positives_below_top_beam);
  const HumanExpertOptions set =
      perception_options(parse_config("", "test.yaml",
                                      {"labels.human_positives_min_side_m=0.15", "labels.human_positives_off_static_map=false",
                                       "labels.human_positives_min_thickness_m=0.05",
                                       "labels.human_positives_below_top_beam=true"}))
          .tracking.labels.human;
  EXPECT_EQ(set.positives_min_side_m, 0.15);
  EXPECT_FALSE(set.positives_off_static_map);
  EXPECT_EQ(set.positives_min_thickness_m, 0.05);
  EXPECT_TRUE(set.positives_below_top_beam);
}

TEST(DaemonConfigTest, SetCreatesASectionTheFileLeavesOut) {
  const DaemonConfig c = parse_config("log:\n  level: warn\n", "test.yaml", {"status.port=1234"});
  EXPECT_EQ(c.status.port, 1234);
  EXPECT_EQ(c.log.level, "warn");
}

TEST(DaemonConfigTest, UnknownKeyErrorNamesTheKeyPathAndLine) {
  const std::string e = error_of([] { parse_config("vlp16:\n  port: 2368\n  prot: 5\n", "motld.yaml"); });
  EXPECT_NE(e.find("motld.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'vlp16.prot'"), std::string::npos) << e;
  EXPECT_NE(e.find("port"), std::string::npos) << e;  // lists the valid keys
}

TEST(DaemonConfigTest, UnknownTopLevelSectionIsRejected) {
  const std::string e = error_of([] { parse_config("\n\nkinect:\n  port: 1\n", "motld.yaml"); });
  EXPECT_NE(e.find("motld.yaml:3:1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'kinect'"), std::string::npos) << e;
}

TEST(DaemonConfigTest, BadValueTypeErrorNamesTheKeyLineAndValue) {
  const std::string e = error_of([] { parse_config("status:\n  port: eighty\n", "motld.yaml"); });
  EXPECT_NE(e.find("motld.yaml:2:9"), std::string::npos) << e;
  EXPECT_NE(e.find("status.port"), std::string::npos) << e;
  EXPECT_NE(e.find("'eighty'"), std::string::npos) << e;
}

TEST(DaemonConfigTest, OutOfRangeAndInvalidValuesAreRejected) {
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  port: 70000\n", "f"); }).find("vlp16.port"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  port: -1\n", "f"); }).find("vlp16.port"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  port: 2368.5\n", "f"); }).find("vlp16.port"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  queue_capacity: 1\n", "f"); }).find("queue_capacity"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  cut_azimuth_deg: 360\n", "f"); }).find("cut_azimuth_deg"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  bind_address: localhost\n", "f"); }).find("bind_address"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  sender: [1, 2]\n", "f"); }).find("a sequence"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("log:\n  level: loud\n", "f"); }).find("log.level"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16: 5\n", "f"); }).find("expected a mapping"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  position_port: 2368\n", "f"); }).find("must differ"),
            std::string::npos);
}

TEST(DaemonConfigTest, DuplicateKeysAreRejected) {
  const std::string e = error_of([] { parse_config("vlp16:\n  port: 1\n  port: 2\n", "f.yaml"); });
  EXPECT_NE(e.find("duplicate key 'vlp16.port'"), std::string::npos) << e;
}

TEST(DaemonConfigTest, SyntaxErrorsCarryTheLine) {
  const std::string e = error_of([] { parse_config("vlp16:\n  port: [1,\n", "f.yaml"); });
  EXPECT_NE(e.find("f.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

// `bind_address: ::` is not YAML (a map value may not begin with ':'); the error says how to write it.
TEST(DaemonConfigTest, AnUnquotedIpv6AnyAddressIsExplained) {
  const std::string e = error_of([] { parse_config("status:\n  bind_address: ::\n", "f.yaml"); });
  EXPECT_NE(e.find("f.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("needs quotes: \"::\""), std::string::npos) << e;
  EXPECT_EQ(parse_config("status:\n  bind_address: \"::\"\n", "f.yaml").status.bind_address, "::");
  EXPECT_EQ(parse_config("", "f.yaml", {"status.bind_address=::"}).status.bind_address, "::");
}

TEST(DaemonConfigTest, SetErrorsSayTheyCameFromSet) {
  const std::string bad_value = error_of([] { parse_config("vlp16:\n  port: 2368\n", "f.yaml", {"vlp16.port=abc"}); });
  EXPECT_EQ(bad_value.rfind("--set vlp16.port=abc: vlp16.port:", 0), 0u) << bad_value;

  const std::string unknown = error_of([] { parse_config("", "f.yaml", {"vlp16.prot=1"}); });
  EXPECT_EQ(unknown.rfind("--set vlp16.prot=1: unknown key 'vlp16.prot'", 0), 0u) << unknown;

  const std::string unknown_section = error_of([] { parse_config("", "f.yaml", {"foo.bar=1"}); });
  EXPECT_NE(unknown_section.find("--set foo.bar=1: unknown key 'foo'"), std::string::npos) << unknown_section;

  EXPECT_NE(error_of([] { parse_config("", "f", {"vlp16.port"}); }).find("expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("", "f", {"=1"}); }).find("expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("", "f", {"vlp16..port=1"}); }).find("empty component"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("vlp16:\n  port: 1\n", "f", {"vlp16.port.x=1"}); }).find("not a mapping"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("", "f", {"vlp16.port.x=1"}); }).find("--set vlp16.port.x=1: vlp16.port:"),
            std::string::npos);
}

TEST(DaemonConfigTest, SetWithAnEmptyValueClearsAString) {
  const DaemonConfig c = parse_config("vlp16:\n  sender: 10.0.0.1\n", "f", {"vlp16.sender="});
  EXPECT_EQ(c.vlp16.sender, "");
}

TEST(DaemonConfigTest, PrintedConfigParsesBackToTheSameValues) {
  const DaemonConfig c = parse_config("", "f", {"vlp16.port=1", "vlp16.cut_azimuth_deg=12.25", "log.level=off",
                                                "vlp16.multicast_group=239.1.2.3", "status.log_interval_s=0.5"});
  const std::string yaml = to_yaml(c);
  EXPECT_EQ(to_yaml(parse_config(yaml, "printed")), yaml) << yaml;
}

TEST(DaemonConfigTest, ConfigDocumentationMentionsEveryKey) {
  const std::string doc = read_file(std::string(MOTL_SOURCE_DIR) + "/README.md");
  ASSERT_FALSE(doc.empty());
  for (const std::string& key : config_keys()) EXPECT_NE(doc.find("`" + key + "`"), std::string::npos) << key;
}

TEST(DaemonConfigTest, MissingFileIsAClearError) {
  const std::string e = error_of([] { load_config(std::string("no-such-dir/motld.yaml"), {}); });
  EXPECT_NE(e.find("no-such-dir/motld.yaml: cannot read"), std::string::npos) << e;
}

TEST(DaemonConfigTest, ADirectoryIsNotAConfigurationFile) {
  const std::string dir = std::string(MOTL_SOURCE_DIR) + "/config";
  const std::string e = error_of([&dir] { load_config(dir, {}); });
  EXPECT_EQ(e.rfind(dir + ": cannot read the configuration file", 0), 0u) << e;
  EXPECT_NE(e.find("directory"), std::string::npos) << e;
}

TEST(DaemonConfigTest, EveryQueueAndSizeKeyHasAnUpperBound) {
  for (const char* key : {"vlp16.queue_capacity", "detection.queue_capacity", "tracker.queue_capacity",
                          "learner.queue_capacity", "odometry.queue_capacity", "learner.max_samples",
                          "learner.validation_per_class", "learner.batch_positives", "learner.batch_negatives",
                          "detection.min_cluster_points", "detection.max_cluster_points", "tracker.lidar3d_seq_size"}) {
    const std::string set = std::string(key) + "=200000000";
    const std::string e = error_of([&set] { parse_config("", "f", {set}); });
    EXPECT_EQ(e.rfind("--set " + set + ": " + key + ": expected ", 0), 0u) << e;
  }
}

TEST(DaemonConfigTest, NumbersThatVanishOrExplodeAsFloatsAreRefused) {
  // core/ takes these as float (or divides by them): 1e-300 would become 0, 1e300 infinity.
  for (const char* key : {"detection.tolerance_step_m", "detection.max_range_m", "detection.max_width_m",
                          "detection.max_depth_m", "detection.max_height_m", "tracker.lidar3d_noise_x",
                          "tracker.lidar3d_noise_y", "tracker.accel_std_mps2", "tracker.std_limit_m",
                          "tracker.lidar3d_seq_time_s"}) {
    for (const char* value : {"1e-300", "1e300"}) {
      const std::string set = std::string(key) + "=" + value;
      const std::string e = error_of([&set] { parse_config("", "f", {set}); });
      EXPECT_EQ(e.rfind("--set " + set + ": " + key + ": expected ", 0), 0u) << e;
    }
  }
  for (const char* key : {"detection.sensor_x_m", "detection.sensor_y_m", "detection.sensor_z_m", "detection.z_min_m",
                          "detection.z_max_m", "detection.min_range_m", "detection.min_width_m",
                          "detection.min_depth_m", "detection.min_height_m", "labels.human_positives_min_side_m",
                          "labels.human_positives_min_thickness_m"}) {
    const std::string set = std::string(key) + "=1e300";
    const std::string e = error_of([&set] { parse_config("", "f", {set}); });
    EXPECT_EQ(e.rfind("--set " + set + ": " + key + ": expected ", 0), 0u) << e;
  }
  const DaemonConfig smallest = parse_config("", "f", {"detection.tolerance_step_m=0.001"});
  EXPECT_GT(static_cast<float>(smallest.detection.tolerance_step_m), 0.0f);
}

TEST(DaemonConfigTest, Ipv6AddressesNeedNoQuotingInSet) {
  EXPECT_EQ(parse_config("", "f", {"status.bind_address=::"}).status.bind_address, "::");
  EXPECT_EQ(parse_config("", "f", {"status.bind_address=::1"}).status.bind_address, "::1");
  EXPECT_EQ(parse_config("status:\n  bind_address: '::'\n", "f").status.bind_address, "::");
  // The UDP sockets are IPv4 only: refused with a reason, not as YAML nonsense.
  const std::string e = error_of([] { parse_config("", "f", {"vlp16.bind_address=::"}); });
  EXPECT_EQ(e.rfind("--set vlp16.bind_address=::: vlp16.bind_address: ", 0), 0u) << e;
  EXPECT_NE(e.find("IPv4"), std::string::npos) << e;
}

TEST(DaemonConfigTest, UdpPortsThatWouldCollideAtStartupAreRefused) {
  const std::string data = error_of([] { parse_config("", "f", {"odometry.enabled=true", "odometry.port=2368"}); });
  EXPECT_NE(data.find("odometry.port: must differ from vlp16.port"), std::string::npos) << data;
  const std::string position =
      error_of([] { parse_config("", "f", {"odometry.enabled=true", "odometry.port=8308"}); });
  EXPECT_NE(position.find("odometry.port: must differ from vlp16.position_port"), std::string::npos) << position;
  // Apart: disabled odometry, ephemeral ports, or two different addresses.
  EXPECT_NO_THROW(parse_config("", "f", {"odometry.port=2368"}));
  EXPECT_NO_THROW(parse_config("", "f", {"odometry.enabled=true", "odometry.port=0", "vlp16.port=0"}));
  EXPECT_NO_THROW(parse_config("", "f", {"odometry.enabled=true", "odometry.port=2368",
                                         "odometry.bind_address=127.0.0.1", "vlp16.bind_address=192.168.1.10"}));
}

TEST(DaemonConfigTest, XtionDepthModesAreTheCamerasOwn) {
  const DaemonConfig c = parse_config("xtion:\n  width: 320\n  height: 240\n  fps: 60\n", "t.yaml");
  EXPECT_EQ(c.xtion.width, 320u);
  EXPECT_EQ(c.xtion.fps, 60u);
  EXPECT_NE(error_of([] { parse_config("xtion:\n  width: 640\n  height: 240\n", "t.yaml"); }).find("xtion.height"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("xtion:\n  fps: 60\n", "t.yaml"); }).find("only at 320x240"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("xtion:\n  width: 800\n", "t.yaml"); }).find("640 or 320"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("upper_body:\n  min_height_m: 2.5\n  max_height_m: 2.0\n", "t.yaml"); })
                .find("upper_body.min_height_m"),
            std::string::npos);
}

}  // namespace
}  // namespace motl::daemon
