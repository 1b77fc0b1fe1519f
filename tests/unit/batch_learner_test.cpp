#include <vector>

#include <gtest/gtest.h>

#include "learning_test_data.hpp"
#include "motl/core/batch_learner.hpp"
#include "motl/core/learner_state_codec.hpp"
#include "motl/core/model_codec.hpp"

namespace motl {
namespace {

LearnerOptions small_options() {
  LearnerOptions o;
  o.batch_positives = 30;
  o.batch_negatives = 20;
  o.validation_per_class = 10;
  o.max_samples = 200;
  o.max_iterations = 5;
  o.pace_negatives = false;  // the paper's first-come quotas; pacing has its own test
  return o;
}

void add_n(BatchLearner& learner, std::int8_t label, std::size_t n, std::mt19937& rng, float separation = 3.0f) {
  for (std::size_t i = 0; i < n; ++i) learner.add(test::toy_sample(label, rng, separation));
}

TEST(BatchLearnerTest, IterationIsDueOnlyWhenBothClassQuotasAreMet) {
  BatchLearner learner(small_options());
  std::mt19937 rng(1);
  add_n(learner, 1, 29, rng);
  add_n(learner, -1, 20, rng);
  // The batch has its 20 negatives: more wait for the next batch (1:1 quotas, not 1:5).
  EXPECT_EQ(learner.add(test::toy_sample(-1, rng)), AddResult::kQuotaFull);
  EXPECT_EQ(learner.state().negatives_seen, 20U);
  EXPECT_FALSE(learner.iteration_due());
  add_n(learner, 1, 1, rng);
  EXPECT_TRUE(learner.iteration_due());
  EXPECT_EQ(learner.add(test::toy_sample(1, rng)), AddResult::kQuotaFull);
  const TrainingJob job = learner.take_job();
  EXPECT_EQ(job.iteration, 1U);
  EXPECT_EQ(job.samples.size(), 50U);
  EXPECT_FALSE(learner.iteration_due());  // a new batch starts
  add_n(learner, -1, 20, rng);
  EXPECT_FALSE(learner.iteration_due());
  add_n(learner, 1, 30, rng);
  EXPECT_TRUE(learner.iteration_due());
}

TEST(BatchLearnerTest, NewOptionsTakeEffectAtOnceButTheStoreBoundsStay) {
  BatchLearner learner(small_options());
  std::mt19937 rng(2);
  add_n(learner, 1, 10, rng);
  add_n(learner, -1, 20, rng);
  EXPECT_FALSE(learner.iteration_due());
  LearnerOptions next = small_options();
  next.batch_positives = 10;  // the batch already has its 10 positives: due now
  next.svm.c = 2.0;
  next.max_samples = 20;            // kept at 200: the store was filled under it
  next.validation_per_class = 100;  // kept at 10
  learner.set_options(next);
  EXPECT_TRUE(learner.iteration_due());
  EXPECT_EQ(learner.options().batch_positives, 10u);
  EXPECT_DOUBLE_EQ(learner.options().svm.c, 2.0);
  EXPECT_EQ(learner.options().max_samples, 200u);
  EXPECT_EQ(learner.options().validation_per_class, 10u);
}

TEST(BatchLearnerTest, RetrainsOnAllSamplesSoFarAndCountsIterations) {
  LearnerOptions o = small_options();
  o.halt_on_stability = false;
  BatchLearner learner(o);
  std::mt19937 rng(2);
  std::size_t expected = 0;
  for (std::uint32_t i = 1; i <= 3; ++i) {
    add_n(learner, 1, 30, rng, 0.5f + static_cast<float>(i));  // the classifier keeps moving
    add_n(learner, -1, 20, rng, 0.5f + static_cast<float>(i));
    expected += 50;
    ASSERT_TRUE(learner.iteration_due());
    IterationReport report;
    const auto model = learner.run_iteration(&report);
    EXPECT_EQ(report.iteration, i);
    EXPECT_EQ(report.samples, expected);
    EXPECT_EQ(model->iteration(), i);
    EXPECT_EQ(report.delta.has_value(), i > 1);
  }
  EXPECT_EQ(learner.state().iteration, 3U);
  EXPECT_EQ(learner.state().stability.size(), 3U);
  EXPECT_EQ(learner.state().stability[0], 0.0);
  EXPECT_GE(learner.state().stability[2], learner.state().stability[1]);
}

TEST(BatchLearnerTest, HaltsAfterMaxIterations) {
  LearnerOptions o = small_options();
  o.max_iterations = 2;
  o.halt_on_stability = false;
  BatchLearner learner(o);
  std::mt19937 rng(3);
  for (int i = 0; i < 2; ++i) {
    add_n(learner, 1, 30, rng);
    add_n(learner, -1, 20, rng);
    learner.run_iteration();
  }
  EXPECT_TRUE(learner.state().halted);
  EXPECT_EQ(learner.add(test::toy_sample(1, rng)), AddResult::kHalted);
  add_n(learner, 1, 30, rng);
  add_n(learner, -1, 20, rng);
  EXPECT_FALSE(learner.iteration_due());
}

TEST(BatchLearnerTest, HaltsWhenStabilityStopsGrowing) {
  LearnerOptions o = small_options();
  o.max_samples = 100;  // 50 per class: full after the first batch
  o.batch_positives = 50;
  o.batch_negatives = 50;
  BatchLearner learner(o);
  std::mt19937 rng(4);
  add_n(learner, 1, 50, rng);
  add_n(learner, -1, 50, rng);
  IterationReport first;
  learner.run_iteration(&first);
  EXPECT_FALSE(first.halted);
  // Identical training set (the reservoir keeps what it has with probability 50/n; force it by
  // sending samples that change nothing: same blobs, well separated) -> tiny change.
  add_n(learner, 1, 50, rng);
  add_n(learner, -1, 50, rng);
  IterationReport second;
  learner.run_iteration(&second);
  ASSERT_TRUE(second.delta.has_value());
  EXPECT_LT(*second.delta, o.stability_min_growth);
  EXPECT_TRUE(second.halted);
  EXPECT_DOUBLE_EQ(second.stability, *second.delta);
}

TEST(BatchLearnerTest, StoreIsBoundedPerClassAndEvictionIsDeterministic) {
  LearnerOptions o = small_options();
  o.max_samples = 40;
  auto run = [&o] {
    BatchLearner learner(o);
    std::mt19937 rng(5);
    for (int i = 0; i < 500; ++i) {
      Sample s = test::toy_sample(i % 3 == 0 ? -1 : 1, rng);
      s.source_id = static_cast<std::uint64_t>(i);
      learner.add(s);
      if (learner.iteration_due()) learner.take_job();  // start the next batch, no training
    }
    return learner.state();
  };
  const LearnerState a = run();
  const LearnerState b = run();
  EXPECT_EQ(a.positives.size(), 20U);
  EXPECT_EQ(a.negatives.size(), 20U);
  // Negatives are the scarcer class here (1 in 3) and all fit their quotas; positives beyond a
  // batch's quota waited for negatives and were not used.
  EXPECT_EQ(a.negatives_seen, 167U);
  EXPECT_LT(a.positives_seen, 333U);
  EXPECT_GE(a.positives_seen, 240U);
  EXPECT_EQ(serialize_learner_state(a), serialize_learner_state(b));
  // A uniform reservoir keeps late samples too, not only the first 20.
  std::uint64_t latest = 0;
  for (const Sample& s : a.positives) latest = std::max(latest, s.source_id);
  EXPECT_GT(latest, 100U);
}

TEST(BatchLearnerTest, RejectsInvalidSamplesWithoutCountingThem) {
  BatchLearner learner(small_options());
  std::mt19937 rng(6);
  Sample bad = test::toy_sample(1, rng);
  bad.label = 0;
  EXPECT_EQ(learner.add(bad), AddResult::kRejected);
  Sample nan = test::toy_sample(1, rng);
  nan.features[3] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(learner.add(nan), AddResult::kRejected);
  EXPECT_EQ(learner.state().positives_seen, 0U);
  EXPECT_EQ(learner.add(test::toy_sample(1, rng)), AddResult::kStored);
}

TEST(BatchLearnerTest, ResumesFromASerialisedStateAsIfNeverStopped) {
  LearnerOptions o = small_options();
  o.halt_on_stability = false;
  std::mt19937 rng(7);
  std::vector<Sample> stream;
  for (int i = 0; i < 300; ++i) stream.push_back(test::toy_sample(i % 2 == 0 ? 1 : -1, rng, 1.0f));
  BatchLearner straight(o);
  BatchLearner first_half(o);
  std::shared_ptr<const Model> last;
  for (std::size_t i = 0; i < 150; ++i) {
    straight.add(stream[i]);
    first_half.add(stream[i]);
    if (straight.iteration_due()) straight.run_iteration();
    if (first_half.iteration_due()) last = first_half.run_iteration();
  }
  ASSERT_NE(last, nullptr);
  const Model reloaded = deserialize(serialize(*last));
  BatchLearner resumed(o, deserialize_learner_state(serialize_learner_state(first_half.state())), &reloaded);
  std::shared_ptr<const Model> a, b;
  for (std::size_t i = 150; i < stream.size(); ++i) {
    straight.add(stream[i]);
    resumed.add(stream[i]);
    if (straight.iteration_due()) a = straight.run_iteration();
    if (resumed.iteration_due()) b = resumed.run_iteration();
  }
  EXPECT_EQ(serialize_learner_state(straight.state()), serialize_learner_state(resumed.state()));
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(serialize(*a), serialize(*b));
}

TEST(LearnerStateCodecTest, RefusesTruncatedAndFlippedFiles) {
  BatchLearner learner(small_options());
  std::mt19937 rng(8);
  add_n(learner, 1, 5, rng);
  add_n(learner, -1, 5, rng);
  const std::vector<std::uint8_t> bytes = serialize_learner_state(learner.state());
  for (std::size_t size = 0; size < bytes.size(); size += 7) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
    EXPECT_THROW(deserialize_learner_state(cut), SampleStoreFormatError) << size;
  }
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::vector<std::uint8_t> bad = bytes;
    bad[i] ^= 0x10;
    EXPECT_THROW(deserialize_learner_state(bad), SampleStoreFormatError) << i;
  }
}

TEST(BatchLearnerTest, PacedNegativesFollowThePositivesOfTheBatch) {
  LearnerOptions o = small_options();
  o.pace_negatives = true;
  o.pace_slack = 4;
  BatchLearner learner(o);
  std::mt19937 rng(5);
  // Negatives come first, as clutter does: only the slack's worth (4 positives' share) is taken.
  std::size_t taken = 0, paced = 0;
  for (int i = 0; i < 50; ++i) {
    const AddResult r = learner.add(test::toy_sample(-1, rng));
    taken += r == AddResult::kStored || r == AddResult::kNotKept;
    paced += r == AddResult::kPaced;
  }
  EXPECT_EQ(taken, 3u);  // 3 * 30 < 4 * 20 <= 4 * 30
  EXPECT_EQ(paced, 47u);
  EXPECT_EQ(learner.state().negatives_seen, 3u);
  // Each positive lets 20/30 of a negative in: interleaved, the batch fills in step.
  for (int k = 0; k < 30; ++k) {
    learner.add(test::toy_sample(1, rng));
    for (int j = 0; j < 3; ++j) learner.add(test::toy_sample(-1, rng));
    const double negatives = static_cast<double>(learner.state().batch_negatives);
    const double positives = static_cast<double>(learner.state().batch_positives);
    EXPECT_LE(negatives * 30.0, (positives + 4.0) * 20.0 + 30.0);
  }
  EXPECT_TRUE(learner.iteration_due());
}

TEST(BatchLearnerTest, ATrajectorysNegativesAreNeverPacedOutButCountInTheQuota) {
  LearnerOptions o = small_options();
  o.pace_negatives = true;
  o.pace_slack = 4;
  BatchLearner learner(o);
  std::mt19937 rng(6);
  // Clutter fills the pace; then a trajectory's human-sized negatives still get in ...
  for (int i = 0; i < 50; ++i) learner.add(test::toy_sample(-1, rng));
  ASSERT_EQ(learner.state().batch_negatives, 3u);
  Sample human_sized = test::toy_sample(-1, rng);
  human_sized.from_trajectory = true;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(learner.add(human_sized), AddResult::kStored) << i;
  EXPECT_EQ(learner.state().batch_negatives, 13u);
  // ... and clutter waits until the positives catch up with them.
  EXPECT_EQ(learner.add(test::toy_sample(-1, rng)), AddResult::kPaced);
  // The batch's quota still holds, whatever the negatives' source.
  for (int i = 0; i < 40; ++i) learner.add(human_sized);
  EXPECT_EQ(learner.state().batch_negatives, static_cast<std::uint64_t>(o.batch_negatives));
  EXPECT_EQ(learner.add(human_sized), AddResult::kQuotaFull);
  // A positive from a trajectory is a positive as before.
  Sample positive = test::toy_sample(1, rng);
  positive.from_trajectory = true;
  EXPECT_EQ(learner.add(positive), AddResult::kStored);
}

}  // namespace
}  // namespace motl
