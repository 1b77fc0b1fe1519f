// SIGHUP (systemctl reload) as an operator uses it: a changed log level and statistics interval
// are applied at once, a key that cannot change live is named and kept, an invalid file is
// refused with its line and the running configuration kept; motld keeps running throughout and
// stops cleanly.

#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "motl/daemon/config.hpp"
#include "motl/daemon/daemon.hpp"
#include "process_util.hpp"

namespace {

using namespace motl::test;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MotldReloadTest, SighupAppliesWhatCanChangeLiveNamesTheRestAndRefusesABadFile) {
  const fs::path dir = make_temp_dir("motl-reload");
  ASSERT_FALSE(dir.empty());
  const fs::path config = dir / "motld.yaml", ready = dir / "motld.ready", err = dir / "motld.err";
  std::ofstream(config) << "log:\n  level: info\nstatus:\n  log_interval_s: 3600\nlearner:\n  svm_c: 8\n";
  // The output target is a live key too: a receiver for it once the reload names it.
  std::vector<std::string> command = motld_command(MOTLD_PATH, dir, ready);
  command.insert(command.begin() + 1, {"--config", config.string()});
  const pid_t motld = spawn(command, dir / "motld.out", err);
  ASSERT_GT(motld, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(30))) << read_text(err);
  EXPECT_EQ(count(read_text(err), "] vlp16: datagrams"), 0u);  // no statistics line within the hour

  const std::uint16_t status_port =
      static_cast<std::uint16_t>(std::stoi(read_key_values(ready).at("status_port")));
  EXPECT_NE(http_get(status_port, "/status").find("\"output\":{\"enabled\":false"), std::string::npos);
  // The interval, the level, a label threshold, the SVM's C and the output target change live;
  // the sample store's bound and the VLP-16's port need a restart.
  std::ofstream(config, std::ios::trunc)
      << "log:\n  level: debug\nstatus:\n  log_interval_s: 0.5\nlearner:\n  svm_c: 2\n  max_samples: 4000\n"
         "labels:\n  sigma_t: 0.8\noutput:\n  address: 127.0.0.1\n  port: 7399\nvlp16:\n  cut_azimuth_deg: 90\n";
  ::kill(motld, SIGHUP);
  ASSERT_TRUE(poll_until([&] { return read_text(err).find("SIGHUP: applied") != std::string::npos; },
                         std::chrono::seconds(10)))
      << read_text(err);
  std::string text = read_text(err);
  EXPECT_NE(text.find("SIGHUP: applied status.log_interval_s, log.level, labels.sigma_t, learner.svm_c, "
                      "output.address, output.port"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("SIGHUP: vlp16.cut_azimuth_deg, learner.max_samples changed but need a restart; running "
                      "with the old values"),
            std::string::npos)
      << text;
  // The learner took its new parameters; the output is on.
  EXPECT_TRUE(poll_until([&] { return read_text(err).find("learner: reconfigured") != std::string::npos; },
                         std::chrono::seconds(10)))
      << read_text(err);
  EXPECT_NE(read_text(err).find("svm C 2 gamma 0.02"), std::string::npos) << read_text(err);
  EXPECT_NE(http_get(status_port, "/status").find("\"output\":{\"enabled\":true"), std::string::npos);
  // Statistics lines now come every half second.
  EXPECT_TRUE(poll_until([&] { return count(read_text(err), "] vlp16: datagrams") >= 3; }, std::chrono::seconds(10)))
      << read_text(err);

  // A file that does not parse: refused with its line, the running configuration kept.
  std::ofstream(config, std::ios::trunc) << "log:\n  level: [warn\n";
  ::kill(motld, SIGHUP);
  ASSERT_TRUE(poll_until([&] { return read_text(err).find("configuration refused") != std::string::npos; },
                         std::chrono::seconds(10)))
      << read_text(err);
  EXPECT_NE(read_text(err).find("SIGHUP: configuration refused, running one kept: " + config.string() + ":"),
            std::string::npos)
      << read_text(err);
  // One that parses but is invalid (an unknown key): refused too.
  std::ofstream(config, std::ios::trunc) << "log:\n  levle: warn\n";
  ::kill(motld, SIGHUP);
  EXPECT_TRUE(poll_until([&] { return count(read_text(err), "configuration refused") >= 2; }, std::chrono::seconds(10)))
      << read_text(err);
  EXPECT_NE(read_text(err).find("levle"), std::string::npos);
  // Still running, still logging at the applied interval.
  const std::size_t lines = count(read_text(err), "] vlp16: datagrams");
  EXPECT_TRUE(poll_until([&] { return count(read_text(err), "] vlp16: datagrams") > lines; }, std::chrono::seconds(10)));

  ::kill(motld, SIGTERM);
  const int status = wait_for(motld, std::chrono::seconds(30));
  EXPECT_TRUE(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(err);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

TEST(ReloadPlanTest, OnlyTheLiveKeysAreApplied) {
  using motl::daemon::DaemonConfig;
  const DaemonConfig running = motl::daemon::parse_config("", "defaults");
  EXPECT_TRUE(motl::daemon::plan_reload(running, running).applied.empty());
  EXPECT_TRUE(motl::daemon::plan_reload(running, running).need_restart.empty());
  const DaemonConfig loaded =
      motl::daemon::parse_config("log: {level: warn}\nvlp16: {port: 2400}\nlabels: {mode: all}\n", "new");
  const motl::daemon::ReloadPlan plan = motl::daemon::plan_reload(running, loaded);
  EXPECT_EQ(plan.applied, std::vector<std::string>{"log.level"});
  EXPECT_EQ(plan.need_restart, (std::vector<std::string>{"vlp16.port", "labels.mode"}));
}

TEST(ReloadPlanTest, TheRunningConfigurationTakesTheLiveKeysAndKeepsTheRest) {
  using motl::daemon::DaemonConfig;
  const DaemonConfig running = motl::daemon::parse_config("", "defaults");
  const DaemonConfig loaded = motl::daemon::parse_config(
      "labels: {mode: all, sigma_t: 0.9}\nlearner: {svm_gamma: 0.05, batch_positives: 50, max_samples: 2000}\n"
      "output: {address: 127.0.0.1, detections: false}\nvlp16: {port: 2400}\n",
      "new");
  const DaemonConfig next = motl::daemon::with_live_keys(running, loaded);
  EXPECT_DOUBLE_EQ(next.labels.sigma_t, 0.9);
  EXPECT_EQ(next.labels.mode, running.labels.mode);
  EXPECT_DOUBLE_EQ(next.learner.svm_gamma, 0.05);
  EXPECT_EQ(next.learner.batch_positives, 50u);
  EXPECT_EQ(next.learner.max_samples, running.learner.max_samples);
  EXPECT_EQ(next.output.address, "127.0.0.1");
  EXPECT_FALSE(next.output.detections);
  EXPECT_EQ(next.vlp16.port, running.vlp16.port);
  // What the plan applies is exactly what the next configuration changed.
  const motl::daemon::ReloadPlan plan = motl::daemon::plan_reload(running, loaded);
  EXPECT_EQ(motl::daemon::changed_keys(running, next), plan.applied);
}

}  // namespace
