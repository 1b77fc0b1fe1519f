// Stopping motld during a training, as systemd does it (SIGTERM, then SIGKILL after
// TimeoutStopSec): the stop must not wait for the training, whatever the load. The state
// directory is seeded with a sample store whose batch is due, so motld starts training at once;
// the test hook learner.test_training_hold_s makes that training last an hour. motld must exit 0
// well before the test's generous bound, keep every sample, keep the previous model file as it
// was, and the next start must train the abandoned iteration. Run idle and beside eight busy
// processes (more runnable threads than the two cores of the CI machine) for the stops.

#include <signal.h>

#include <cstdio>
#include <optional>

#include <gtest/gtest.h>

#include "../unit/learning_test_data.hpp"
#include "motl/daemon/model_store.hpp"
#include "process_util.hpp"

namespace {

using namespace motl::test;
using motl::daemon::load_latest_model;
using motl::daemon::load_learner_state;
using motl::daemon::read_whole_file;
using motl::daemon::save_learner_state;

constexpr std::size_t kBatch = 100;

// A store of 100 + 100 samples whose batch is complete: the first iteration is due.
void seed_due_store(const fs::path& state_dir) {
  motl::LearnerState state;
  for (const motl::Sample& s : toy_samples(2 * kBatch, 71)) (s.label == 1 ? state.positives : state.negatives).push_back(s);
  state.positives_seen = state.batch_positives = kBatch;
  state.negatives_seen = state.batch_negatives = kBatch;
  state.rng_state = 1;
  save_learner_state(state_dir, state);
}

// Processes that only burn CPU until destroyed.
class BusyProcesses {
 public:
  explicit BusyProcesses(int count) {
    for (int i = 0; i < count; ++i) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        for (volatile unsigned long x = 0;; x = x + 1) {
        }
      }
      if (pid > 0) pids_.push_back(pid);
    }
  }
  ~BusyProcesses() {
    for (const pid_t pid : pids_) ::kill(pid, SIGKILL);
    for (const pid_t pid : pids_) wait_for(pid, std::chrono::seconds(10));
  }
  std::size_t size() const { return pids_.size(); }

 private:
  std::vector<pid_t> pids_;
};

class MotldStopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir("motl-stop");
    ASSERT_FALSE(dir_.empty());
  }
  void TearDown() override {
    if (motld_ > 0) {
      ::kill(motld_, SIGKILL);
      wait_for(motld_, std::chrono::seconds(10));
    }
    fs::remove_all(dir_);
  }

  std::uint16_t start(const std::string& name, double hold_s) {
    const fs::path ready = dir_ / (name + ".ready");
    motld_ = spawn(motld_command(MOTLD_PATH, dir_, ready,
                                 {"learner.batch_positives=" + std::to_string(kBatch),
                                  "learner.batch_negatives=" + std::to_string(kBatch),
                                  "learner.test_training_hold_s=" + std::to_string(hold_s)}),
                   dir_ / (name + ".out"), dir_ / (name + ".err"));
    EXPECT_GT(motld_, 0);
    EXPECT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(60)))
        << read_text(dir_ / (name + ".err"));
    return static_cast<std::uint16_t>(std::stoi(read_key_values(ready)["status_port"]));
  }

  // SIGTERM while /status says a training runs; returns the wait status and prints the time.
  int stop_during_training(std::uint16_t status_port, const std::string& name) {
    std::string status;
    EXPECT_TRUE(poll_until(
        [&] {
          status = http_get(status_port, "/status");
          return status.find("\"training\":true") != std::string::npos;
        },
        std::chrono::seconds(60)))
        << status << read_text(dir_ / (name + ".err"));
    const auto signalled = Clock::now();
    ::kill(motld_, SIGTERM);
    // An hour-long training would outlast this bound; a clean stop is seconds even when loaded.
    const int exit_status = wait_for(motld_, std::chrono::seconds(60));
    std::printf("%s: SIGTERM to exit during a training: %.3f s\n", name.c_str(),
                std::chrono::duration<double>(Clock::now() - signalled).count());
    if (exit_status != -1) motld_ = -1;
    return exit_status;
  }

  void stop_abandon_and_resume(int busy) {
    const fs::path state_dir = dir_ / "state";
    seed_due_store(state_dir);
    std::optional<BusyProcesses> load(busy);
    ASSERT_EQ(load->size(), static_cast<std::size_t>(busy));

    // 1. Stop during the first training: nothing trained, nothing lost.
    int stopped = stop_during_training(start("first", 3600), "first");
    ASSERT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir_ / "first.err");
    EXPECT_NE(read_text(dir_ / "first.err").find("abandoned"), std::string::npos) << read_text(dir_ / "first.err");
    EXPECT_FALSE(fs::exists(state_dir / motl::daemon::kModelFileName));
    auto saved = load_learner_state(state_dir);
    ASSERT_TRUE(saved.state.has_value());
    EXPECT_EQ(saved.state->positives.size(), kBatch);
    EXPECT_EQ(saved.state->negatives.size(), kBatch);
    EXPECT_EQ(saved.state->batch_positives, kBatch);  // still due

    // 2. The next start trains the abandoned iteration from the saved store. Without the load:
    // beside eight busy processes a SCHED_IDLE training gets a few thousandths of a core, so
    // how long it takes says how fast the machine is, not whether the resume works.
    load.reset();
    const std::uint16_t port = start("second", 0);
    std::string status;
    ASSERT_TRUE(poll_until(
        [&] {
          status = http_get(port, "/status");
          return json_number(status, "model_iteration") >= 1;
        },
        std::chrono::seconds(120)))
        << status << read_text(dir_ / "second.err");
    ::kill(motld_, SIGTERM);
    stopped = wait_for(motld_, std::chrono::seconds(60));
    motld_ = -1;
    ASSERT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir_ / "second.err");
    const std::vector<std::uint8_t> model = read_whole_file(state_dir / motl::daemon::kModelFileName);
    ASSERT_EQ(load_latest_model(state_dir).model->iteration(), 1U);

    // 3. With a model on disk (and the load again): stop during the second iteration's training;
    // the model file is the first iteration's, byte for byte, and it is the one the next start loads.
    load.emplace(busy);
    saved = load_learner_state(state_dir);
    ASSERT_TRUE(saved.state.has_value());
    saved.state->batch_positives = saved.state->batch_negatives = kBatch;
    save_learner_state(state_dir, *saved.state);
    stopped = stop_during_training(start("third", 3600), "third");
    ASSERT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir_ / "third.err");
    EXPECT_EQ(read_whole_file(state_dir / motl::daemon::kModelFileName), model);
    const std::uint16_t again = start("fourth", 3600);
    status = http_get(again, "/status");
    EXPECT_EQ(json_number(status, "model_iteration"), 1) << status;
    EXPECT_EQ(json_number(status, "positives", status.find("\"learner\":")), static_cast<long long>(kBatch)) << status;
    stopped = stop_during_training(again, "fourth");
    EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0) << read_text(dir_ / "fourth.err");
  }

  fs::path dir_;
  pid_t motld_ = -1;
};

TEST_F(MotldStopTest, SigtermDuringATrainingExitsAtOnceKeepsEverythingAndResumes) { stop_abandon_and_resume(0); }

TEST_F(MotldStopTest, SigtermDuringATrainingExitsAtOnceBesideEightBusyProcesses) { stop_abandon_and_resume(8); }

}  // namespace
