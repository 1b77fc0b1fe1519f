// motld's command line, run as a real process: help, version, configuration errors and their
// exit codes, --print-config, and a port that is already taken.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "motl/daemon/config.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs motld with `args` (already shell-quoted where needed) and collects its output; `prefix`
// runs it under another command (e.g. `timeout 20`).
Result run_motld(const std::string& args, const std::string& prefix = "") {
  Result r;
  std::FILE* p = ::popen((prefix + "'" + MOTLD_PATH + "' " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;) r.output.append(buffer, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class MotldCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "motld-cli-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(MotldCliTest, HelpAndVersionExitZero) {
  const Result help = run_motld("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--set KEY=VALUE"), std::string::npos) << help.output;
  const Result version = run_motld("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.output.rfind("motld ", 0), 0u) << version.output;
}

TEST_F(MotldCliTest, UnknownOptionExitsTwo) {
  const Result r = run_motld("--frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not expected: --frobnicate"), std::string::npos) << r.output;
}

TEST_F(MotldCliTest, UnknownKeyInTheFileExitsTwoNamingFileLineAndKey) {
  const fs::path config = write("motld.yaml", "status:\n  port: 0\n  log_intervall_s: 1\n");
  const Result r = run_motld("--config '" + config.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(config.string() + ":3:3: unknown key 'status.log_intervall_s'"), std::string::npos)
      << r.output;
}

TEST_F(MotldCliTest, BadSetValueExitsTwoSayingItCameFromSet) {
  const Result r = run_motld("--set vlp16.queue_capacity=lots");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set vlp16.queue_capacity=lots: vlp16.queue_capacity:"), std::string::npos) << r.output;
}

TEST_F(MotldCliTest, PrintConfigShowsTheEffectiveValuesAsLoadableYaml) {
  const fs::path config = write("motld.yaml", "vlp16:\n  port: 2370\n");
  const Result r = run_motld("--config '" + config.string() + "' --set status.port=8080 --print-config");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const motl::daemon::DaemonConfig printed = motl::daemon::parse_config(r.output, "printed");
  EXPECT_EQ(printed.vlp16.port, 2370);
  EXPECT_EQ(printed.status.port, 8080);
  EXPECT_EQ(printed.vlp16.position_port, 8308);
}

TEST_F(MotldCliTest, ATakenStatusPortExitsOneWithTheReason) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t size = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size);
  const Result r = run_motld("--set vlp16.port=0 --set vlp16.position_port=0 --set state_dir='" +
                             (dir_ / "state").string() + "' --set status.port=" + std::to_string(ntohs(a.sin_port)));
  ::close(fd);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("status: cannot start"), std::string::npos) << r.output;
}

TEST_F(MotldCliTest, ADirectoryAsConfigExitsTwoNamingIt) {
  const Result r = run_motld("--config '" + dir_.string() + "' --check-config");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(dir_.string() + ": cannot read the configuration file"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("configuration OK"), std::string::npos) << r.output;
}

// What startup would refuse (or die of), --check-config refuses first, naming the key.
TEST_F(MotldCliTest, CheckConfigRefusesWhatStartupCannotUse) {
  for (const std::string set : {"learner.queue_capacity=200000000", "detection.tolerance_step_m=1e-300",
                                "odometry.port=2368"}) {
    const Result r = run_motld("--check-config --set odometry.enabled=true --set " + set);
    EXPECT_EQ(r.exit_code, 2) << set << ": " << r.output;
    const std::string key = set.substr(0, set.find('='));
    EXPECT_NE(r.output.find("configuration error: --set " + set + ": " + key + ": "), std::string::npos) << r.output;
  }
}

// The static detectors' files too: a mode that learns from one refuses a file that is missing
// or not what it says (startup exits 1 on it); a mode that does not use it only warns.
TEST_F(MotldCliTest, CheckConfigLoadsTheFilesTheLabelModeLearnsFrom) {
  const fs::path junk = write("junk.model", "not a model\n");
  struct Case {
    std::string sets, key, file;
  };
  for (const Case& c : {Case{"--set hokuyo.enabled=true --set labels.mode=3d+2d --set legs.model=", "legs.model",
                             "leg model "},
                        Case{"--set xtion.enabled=true --set labels.mode=all --set upper_body.template_file=",
                             "upper_body.template_file", "xtion: upper-body template "}}) {
    for (const std::string& path : {(dir_ / "missing").string(), junk.string()}) {
      const Result r = run_motld("--check-config " + c.sets + path);
      EXPECT_EQ(r.exit_code, 2) << c.key << "=" << path << ": " << r.output;
      EXPECT_NE(r.output.find("configuration error: " + c.file + path + ": "), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("configuration OK"), std::string::npos) << r.output;
    }
  }
  // 3D-only tracks without the legs: a warning, and the configuration is fine.
  const Result r = run_motld("--check-config --set hokuyo.enabled=true --set legs.model=" + junk.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: hokuyo: leg model " + junk.string() + ": "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no leg detection (labels.mode 3d-only does not use it)"), std::string::npos) << r.output;
  // The shipped files load.
  const Result shipped = run_motld("--check-config --set hokuyo.enabled=true --set xtion.enabled=true --set labels.mode=all");
  EXPECT_EQ(shipped.exit_code, 0) << shipped.output;
  EXPECT_EQ(shipped.output.find("warning"), std::string::npos) << shipped.output;
}

TEST_F(MotldCliTest, AnIpv6StatusAddressNeedsNoQuoting) {
  const Result r = run_motld("--set status.bind_address=:: --print-config");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(motl::daemon::parse_config(r.output, "printed").status.bind_address, "::");
}

// A state directory that cannot be created (/proc/...) or written (/proc, even by root) stops
// startup. `timeout` ends a motld that runs anyway (exit 124).
TEST_F(MotldCliTest, AStateDirThatCannotBeWrittenExitsOneNamingIt) {
  for (const std::string state_dir : {"/proc/motl-state", "/proc"}) {
    const Result r = run_motld(
        "--set vlp16.port=0 --set vlp16.position_port=0 --set status.port=0 --set state_dir=" + state_dir,
        "timeout 20 ");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("learning: cannot start"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("state directory " + state_dir + ":"), std::string::npos) << r.output;
  }
}

}  // namespace
