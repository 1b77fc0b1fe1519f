#include <chrono>
#include <filesystem>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

#include "learning_test_data.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/daemon/learner_thread.hpp"
#include "motl/daemon/model_store.hpp"

namespace motl::daemon {
namespace {
namespace fs = std::filesystem;

LearnerThreadOptions small_options() {
  LearnerThreadOptions o;
  o.learner.batch_positives = 20;
  o.learner.batch_negatives = 20;
  o.learner.validation_per_class = 10;
  o.learner.halt_on_stability = false;
  o.queue_capacity = 1000;
  o.idle_priority = false;
  o.poll_period = std::chrono::milliseconds(5);
  return o;
}

// Waits for a condition the learner thread makes true; the bound only stops a broken test.
template <typename F>
bool eventually(F condition) {
  for (int i = 0; i < 6000; ++i) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(LearnerThreadTest, TrainsPublishesAndSavesEachIterationAndResumesAfterARestart) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_thread_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ModelSlot slot;
  {
    LearnerThread learner(small_options(), slot, dir);
    learner.start();
    for (const Sample& s : test::toy_samples(80, 41)) ASSERT_TRUE(learner.push(s));
    ASSERT_TRUE(eventually([&] { return learner.stats().iteration == 2 && !learner.stats().training; }));
    const LearnerStats stats = learner.stats();
    EXPECT_EQ(stats.positives_seen, 40U);
    EXPECT_EQ(stats.negatives_seen, 40U);
    EXPECT_EQ(stats.samples_received, 80U);
    EXPECT_EQ(stats.samples_dropped, 0U);
    EXPECT_EQ(stats.save_failures, 0U);
    ASSERT_NE(slot.snapshot(), nullptr);
    EXPECT_EQ(slot.snapshot()->iteration(), 2U);
    for (const Sample& s : test::toy_samples(10, 42)) ASSERT_TRUE(learner.push(s));
    learner.stop();
  }
  EXPECT_EQ(load_latest_model(dir).model->iteration(), 2U);

  ModelSlot restarted_slot;
  LearnerThread restarted(small_options(), restarted_slot, dir);
  restarted.start();
  ASSERT_NE(restarted_slot.snapshot(), nullptr);  // the saved model is published at start
  EXPECT_EQ(restarted_slot.snapshot()->iteration(), 2U);
  EXPECT_EQ(restarted.stats().iteration, 2U);
  EXPECT_EQ(restarted.stats().positives_seen, 45U);  // samples pushed before the stop were kept
  for (const Sample& s : test::toy_samples(30, 43)) ASSERT_TRUE(restarted.push(s));
  ASSERT_TRUE(eventually([&] { return restarted.stats().iteration == 3; }));
  restarted.stop();
  EXPECT_EQ(load_latest_model(dir).model->iteration(), 3U);
  fs::remove_all(dir);
}

TEST(LearnerThreadTest, AFullQueueDropsAndCountsInsteadOfBlocking) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_thread_drop_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ModelSlot slot;
  LearnerThreadOptions o = small_options();
  o.queue_capacity = 4;
  LearnerThread learner(o, slot, dir);  // not started: nothing consumes
  int accepted = 0;
  for (const Sample& s : test::toy_samples(10, 44)) accepted += learner.push(s) ? 1 : 0;
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(learner.stats().samples_dropped, 6U);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace motl::daemon
