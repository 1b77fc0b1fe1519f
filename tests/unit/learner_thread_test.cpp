#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <netinet/in.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "learning_test_data.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/daemon/learner_thread.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/daemon/model_store.hpp"
#include "motl/daemon/training_process.hpp"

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

// An idle learner sleeps until a sample or a stop wakes it (its doorbell), not until a poll: with
// an hour between polls, both are still taken at once.
TEST(LearnerThreadTest, ASampleAndAStopWakeAnIdleLearner) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_wake_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ModelSlot slot;
  LearnerThreadOptions options = small_options();
  options.poll_period = std::chrono::hours(1);
  LearnerThread learner(options, slot, dir);
  learner.start();
  const std::vector<Sample> samples = test::toy_samples(10, 44);
  // One sample taken (so the thread is in its loop), a moment for it to fall asleep, then the rest.
  ASSERT_TRUE(learner.push(samples[0]));
  ASSERT_TRUE(eventually([&] { return learner.stats().samples_received == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  for (std::size_t i = 1; i < samples.size(); ++i) ASSERT_TRUE(learner.push(samples[i]));
  EXPECT_TRUE(eventually([&] { return learner.stats().samples_received == 10; })) << learner.stats().samples_received;
  learner.stop();  // returns: the stop rang the bell (otherwise it would wait for the hour's poll)
  EXPECT_EQ(learner.stats().samples_received, 10u);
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

// A stop during a training that would take an hour (the test hook holds it): stop() does not
// wait for it, the training is abandoned and counted, the model on disk stays the previous one,
// the samples are all saved, and the next start trains the abandoned iteration at once.
TEST(LearnerThreadTest, StopAbandonsATrainingInProgressAndTheNextStartRetrainsIt) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_thread_abandon_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    ModelSlot slot;
    LearnerThread learner(small_options(), slot, dir);
    learner.start();
    for (const Sample& s : test::toy_samples(40, 51)) ASSERT_TRUE(learner.push(s));
    ASSERT_TRUE(eventually([&] { return learner.stats().iteration == 1 && !learner.stats().training; }));
    learner.stop();
  }
  const std::vector<std::uint8_t> model_before = read_whole_file(dir / kModelFileName);

  LearnerThreadOptions held = small_options();
  held.training_hold = std::chrono::hours(1);
  {
    ModelSlot slot;
    LearnerThread learner(held, slot, dir);
    learner.start();
    for (const Sample& s : test::toy_samples(46, 52)) ASSERT_TRUE(learner.push(s));
    ASSERT_TRUE(eventually([&] { return learner.stats().training; }));
    learner.stop();  // would take an hour if it waited for the training
    const LearnerStats stats = learner.stats();
    EXPECT_EQ(stats.trainings_abandoned, 1U);
    EXPECT_EQ(stats.training_failures, 0U);
    EXPECT_EQ(stats.iteration, 1U);
    EXPECT_FALSE(stats.training);
    ASSERT_NE(slot.snapshot(), nullptr);
    EXPECT_EQ(slot.snapshot()->iteration(), 1U);  // the published model is still iteration 1
  }
  EXPECT_EQ(read_whole_file(dir / kModelFileName), model_before);
  const LoadedLearnerState saved = load_learner_state(dir);
  ASSERT_TRUE(saved.state.has_value());
  EXPECT_EQ(saved.state->iteration, 1U);
  EXPECT_EQ(saved.state->positives_seen, 43U);  // 20 + 23: none lost, those queued during training too
  EXPECT_EQ(saved.state->batch_positives, 23U);  // the abandoned batch (20) is due again, plus 3
  EXPECT_EQ(saved.state->batch_negatives, 23U);

  ModelSlot slot;
  LearnerThread restarted(small_options(), slot, dir);
  restarted.start();
  ASSERT_NE(slot.snapshot(), nullptr);
  EXPECT_EQ(slot.snapshot()->iteration(), 1U);
  // No new sample: the abandoned iteration trains from the saved store alone.
  ASSERT_TRUE(eventually([&] { return restarted.stats().iteration == 2 && !restarted.stats().training; }));
  restarted.stop();
  EXPECT_EQ(load_latest_model(dir).model->iteration(), 2U);
  fs::remove_all(dir);
}

// A state directory that stops taking files (disk full, read-only remount; here its path
// becomes a plain file, which fails every save even for root): the periodic save backs off
// instead of retrying at every poll, nothing is lost from memory, and once the directory works
// again the store is saved.
TEST(LearnerThreadTest, AFailingSaveBacksOffAndRecoversWhenTheDirectoryWorksAgain) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_thread_save_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LearnerThreadOptions o = small_options();
  o.learner.batch_positives = o.learner.batch_negatives = 1000;  // no training in this test
  o.save_every_samples = 5;
  o.save_retry_min = std::chrono::milliseconds(100);
  o.save_retry_max = std::chrono::milliseconds(400);
  ModelSlot slot;
  LearnerThread learner(o, slot, dir);
  learner.start();
  fs::remove_all(dir);
  { std::ofstream(dir.string()) << "not a directory"; }
  for (const Sample& s : test::toy_samples(20, 71)) ASSERT_TRUE(learner.push(s));
  ASSERT_TRUE(eventually([&] { return learner.stats().saving_failed; }));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // Polled every 5 ms, an unbounded retry would have failed ~200 times by now; the back-off
  // allows at most one try at 0, 0.1, 0.3, 0.7 and 1.1 s (fewer on a busy machine).
  const LearnerStats failing = learner.stats();
  EXPECT_GE(failing.save_failures, 1U);
  EXPECT_LE(failing.save_failures, 6U);
  EXPECT_EQ(failing.samples_received, 20U);
  EXPECT_NE(failing.last_error.find("sample store not saved"), std::string::npos) << failing.last_error;

  fs::remove(dir);
  fs::create_directories(dir);
  for (const Sample& s : test::toy_samples(10, 72)) ASSERT_TRUE(learner.push(s));
  ASSERT_TRUE(eventually([&] { return !learner.stats().saving_failed; }));
  const LoadedLearnerState saved = load_learner_state(dir);
  ASSERT_TRUE(saved.state.has_value());
  EXPECT_GE(saved.state->positives_seen + saved.state->negatives_seen, 25U);
  learner.stop();
  EXPECT_EQ(load_learner_state(dir).state->positives_seen + load_learner_state(dir).state->negatives_seen, 30U);
  fs::remove_all(dir);
}

// A training that takes long (SCHED_IDLE on a busy machine; held here for 3 s) does not stop the
// learner from taking samples: the queue is drained meanwhile and nothing is dropped.
TEST(LearnerThreadTest, SamplesArrivingDuringALongTrainingAreNotDropped) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_thread_long_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LearnerThreadOptions o = small_options();
  o.queue_capacity = 100;
  o.training_hold = std::chrono::seconds(3);
  ModelSlot slot;
  LearnerThread learner(o, slot, dir);
  learner.start();
  for (const Sample& s : test::toy_samples(40, 81)) ASSERT_TRUE(learner.push(s));
  ASSERT_TRUE(eventually([&] { return learner.stats().training; }));
  // 300 samples, three times the queue, while the training runs.
  int refused = 0;
  for (const Sample& s : test::toy_samples(300, 82)) {
    refused += learner.push(s) ? 0 : 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(refused, 0);
  ASSERT_TRUE(eventually([&] { return learner.stats().iteration >= 1; }));
  learner.stop();
  EXPECT_EQ(learner.stats().samples_dropped, 0U);
  EXPECT_EQ(learner.stats().samples_received, 340U);
  fs::remove_all(dir);
}

// The end of an offline run (`motl run` without --deterministic): everything pushed is learned,
// a training in progress is waited for, not abandoned as at a daemon's stop.
TEST(LearnerThreadTest, WaitUntilIdleReturnsOnlyOnceEveryDueIterationIsTrained) {
  const fs::path dir = fs::temp_directory_path() / ("motl_learner_thread_idle_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LearnerThreadOptions o = small_options();
  o.training_hold = std::chrono::milliseconds(500);
  ModelSlot slot;
  LearnerThread learner(o, slot, dir);
  learner.start();
  for (const Sample& s : test::toy_samples(80, 91)) ASSERT_TRUE(learner.push(s));
  learner.wait_until_idle();
  EXPECT_EQ(learner.stats().iteration, 2U);
  EXPECT_FALSE(learner.stats().training);
  learner.stop();
  EXPECT_EQ(learner.stats().trainings_abandoned, 0U);
  EXPECT_EQ(load_latest_model(dir).model->iteration(), 2U);
  fs::remove_all(dir);
}

TEST(TrainingProcessTest, TrainsTheSameModelAsInProcessTraining) {
  const int cancel = ::eventfd(0, EFD_CLOEXEC);
  ASSERT_GE(cancel, 0);
  const std::vector<Sample> samples = test::toy_samples(120, 61);
  const SvmOptions svm;
  ChildTrainingOptions child;
  child.idle_priority = false;
  const ChildTrainingResult result = train_in_child(samples, svm, 4, child, cancel);
  ASSERT_EQ(result.outcome, ChildTrainingResult::Outcome::kTrained) << result.error;
  ASSERT_NE(result.model, nullptr);
  EXPECT_EQ(result.model->iteration(), 4U);
  EXPECT_EQ(serialize(*result.model), serialize(train_svm(samples, svm, 4)));
  ::close(cancel);
}

TEST(TrainingProcessTest, ReportsATrainingErrorFromTheChild) {
  const int cancel = ::eventfd(0, EFD_CLOEXEC);
  ASSERT_GE(cancel, 0);
  std::vector<Sample> one_class;
  for (const Sample& s : test::toy_samples(20, 62))
    if (s.label == 1) one_class.push_back(s);
  const ChildTrainingResult result = train_in_child(one_class, SvmOptions{}, 1, ChildTrainingOptions{}, cancel);
  EXPECT_EQ(result.outcome, ChildTrainingResult::Outcome::kFailed);
  EXPECT_EQ(result.model, nullptr);
  EXPECT_FALSE(result.error.empty());
  ::close(cancel);
}

TEST(TrainingProcessTest, ACancelKillsTheChildWhateverItIsDoing) {
  const int cancel = ::eventfd(0, EFD_CLOEXEC);
  ASSERT_GE(cancel, 0);
  ChildTrainingOptions held;
  held.hold = std::chrono::hours(1);
  std::thread canceller([cancel] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::uint64_t one = 1;
    ASSERT_EQ(::write(cancel, &one, sizeof one), static_cast<ssize_t>(sizeof one));
  });
  const ChildTrainingResult result = train_in_child(test::toy_samples(40, 63), SvmOptions{}, 1, held, cancel);
  canceller.join();
  EXPECT_EQ(result.outcome, ChildTrainingResult::Outcome::kCancelled);
  EXPECT_EQ(result.model, nullptr);
  ::close(cancel);
}

// A training process that outlives a crashed motld must not keep its UDP ports: it inherits no
// descriptor but stdin, stdout and stderr. Here the parent closes its socket while the child trains, and the port
// must be free at once.
TEST(TrainingProcessTest, TheChildHoldsNoneOfTheParentsDescriptors) {
  const int cancel = ::eventfd(0, EFD_CLOEXEC);
  ASSERT_GE(cancel, 0);
  const int socket_fd = ::socket(AF_INET, SOCK_DGRAM, 0);  // not CLOEXEC: an exec would keep it
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(socket_fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t size = sizeof a;
  ASSERT_EQ(::getsockname(socket_fd, reinterpret_cast<sockaddr*>(&a), &size), 0);
  ChildTrainingOptions held;
  held.hold = std::chrono::hours(1);
  ChildTrainingResult result;
  std::thread trainer([&] { result = train_in_child(test::toy_samples(40, 64), SvmOptions{}, 1, held, cancel); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the child runs (holding, if it kept it)
  ::close(socket_fd);
  const int again = ::socket(AF_INET, SOCK_DGRAM, 0);
  EXPECT_EQ(::bind(again, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
  ::close(again);
  const std::uint64_t one = 1;
  ASSERT_EQ(::write(cancel, &one, sizeof one), static_cast<ssize_t>(sizeof one));
  trainer.join();
  EXPECT_EQ(result.outcome, ChildTrainingResult::Outcome::kCancelled);
  ::close(cancel);
}

TEST(TrainingProcessTest, AMissingTrainerIsAClearFailureNotAHang) {
  const int cancel = ::eventfd(0, EFD_CLOEXEC);
  ASSERT_GE(cancel, 0);
  ChildTrainingOptions missing;
  missing.trainer = "/nonexistent/motl-train";
  const ChildTrainingResult result = train_in_child(test::toy_samples(20, 65), SvmOptions{}, 1, missing, cancel);
  EXPECT_EQ(result.outcome, ChildTrainingResult::Outcome::kFailed);
  EXPECT_NE(result.error.find("/nonexistent/motl-train is missing"), std::string::npos) << result.error;
  ::close(cancel);
}

// The trainer itself, as motld runs it: a request that is not one gets an error reply naming
// the problem (and exit 0: it answered), never a model and never a crash.
TEST(TrainingProcessTest, TheTrainerAnswersAnUnreadableRequestWithAnError) {
  const std::string trainer = default_trainer_path();
  ASSERT_EQ(::access(trainer.c_str(), X_OK), 0) << trainer;
  const fs::path dir = fs::temp_directory_path() / ("motl_trainer_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream garbage(dir / "request");
    garbage << "MOTLJOB not really a request";
  }
  const std::string command =
      "'" + trainer + "' < '" + (dir / "request").string() + "' > '" + (dir / "reply").string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(dir / "reply");
  const std::string reply((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(reply.empty());
  EXPECT_EQ(reply[0], 'E');
  EXPECT_NE(reply.find("training request"), std::string::npos) << reply;
  fs::remove_all(dir);
}

// Trainings are processes of their own: two at once in one process give the same models as one
// after the other (no shared rand(), no shared state).
TEST(TrainingProcessTest, TwoTrainingsAtOnceGiveTheSameModelsAsOneAfterTheOther) {
  const int cancel = ::eventfd(0, EFD_CLOEXEC);
  ASSERT_GE(cancel, 0);
  const std::vector<Sample> a = test::toy_samples(100, 66);
  const std::vector<Sample> b = test::toy_samples(100, 67);
  ChildTrainingResult ra, rb;
  std::thread ta([&] { ra = train_in_child(a, SvmOptions{}, 1, ChildTrainingOptions{}, cancel); });
  std::thread tb([&] { rb = train_in_child(b, SvmOptions{}, 2, ChildTrainingOptions{}, cancel); });
  ta.join();
  tb.join();
  ASSERT_EQ(ra.outcome, ChildTrainingResult::Outcome::kTrained) << ra.error;
  ASSERT_EQ(rb.outcome, ChildTrainingResult::Outcome::kTrained) << rb.error;
  EXPECT_EQ(serialize(*ra.model), serialize(train_svm(a, SvmOptions{}, 1)));
  EXPECT_EQ(serialize(*rb.model), serialize(train_svm(b, SvmOptions{}, 2)));
  ::close(cancel);
}

}  // namespace
}  // namespace motl::daemon
