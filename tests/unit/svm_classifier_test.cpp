#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "learning_test_data.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/core/svm_training.hpp"

namespace motl {
namespace {

using test::toy_samples;

TEST(SvmClassifierTest, LearnsASeparableToyProblem) {
  const Model model = train_svm(toy_samples(200, 1), SvmOptions{}, 1);
  int correct = 0;
  const std::vector<Sample> held_out = toy_samples(100, 2);
  for (const Sample& s : held_out) {
    const double p = model.predict_probability(s.features);
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
    correct += (p > 0.5) == (s.label == 1) ? 1 : 0;
    EXPECT_EQ(model.decision_value(s.features) > 0.0, p > 0.5);
  }
  EXPECT_EQ(correct, 100);
  EXPECT_EQ(model.data().positives, 100U);
  EXPECT_EQ(model.data().negatives, 100U);
  EXPECT_EQ(model.iteration(), 1U);
}

TEST(SvmClassifierTest, DenseFastPathGivesLibsvmsProbabilities) {
  // Overlapping classes (separation 0.5), so probabilities spread over (0, 1) and the pairwise
  // coupling's stopping rule matters; queries from a different draw, some far outside.
  const Model model = train_svm(toy_samples(400, 11, 1, 0.5f), SvmOptions{}, 1);
  std::vector<Sample> queries = toy_samples(300, 12, 1, 0.5f);
  const std::vector<Sample> far = toy_samples(20, 13, 1, 8.0f);
  queries.insert(queries.end(), far.begin(), far.end());
  double lowest = 1.0, highest = 0.0;
  for (const Sample& q : queries) {
    const double fast = model.predict_probability(q.features);
    EXPECT_NEAR(fast, model.reference_probability(q.features), 1e-9);
    lowest = std::min(lowest, fast);
    highest = std::max(highest, fast);
  }
  EXPECT_LT(lowest, 0.1);
  EXPECT_GT(highest, 0.9);
}

TEST(SvmClassifierTest, HumanProbabilityIsThatOfLabelPlusOneWhicheverSampleComesFirst) {
  const std::vector<Sample> held_out = toy_samples(40, 3);
  for (std::int8_t first : {std::int8_t{-1}, std::int8_t{1}}) {
    const Model model = train_svm(toy_samples(100, 4, first), SvmOptions{}, 1);
    for (const Sample& s : held_out) {
      const double p = model.predict_probability(s.features);
      if (s.label == 1) {
        EXPECT_GT(p, 0.8) << "first label " << int{first};
      } else {
        EXPECT_LT(p, 0.2) << "first label " << int{first};
      }
    }
  }
}

// libsvm 3.24 itself puts +1 first for -1/+1 problems, so build the other order by hand: swap
// the classes, negate the decision function (coefficients, rho) and the Platt offset B.
TEST(SvmClassifierTest, HumanProbabilityFollowsTheLabelOrderStoredInTheModel) {
  const Model model = train_svm(toy_samples(100, 5), SvmOptions{}, 1);
  ModelData swapped = model.data();
  ASSERT_EQ(swapped.labels[0], 1);
  const auto n0 = static_cast<std::size_t>(swapped.sv_counts[0]);
  std::vector<double> sv(swapped.support_vectors.begin() + static_cast<std::ptrdiff_t>(n0 * kFeatureCount),
                         swapped.support_vectors.end());
  sv.insert(sv.end(), swapped.support_vectors.begin(),
            swapped.support_vectors.begin() + static_cast<std::ptrdiff_t>(n0 * kFeatureCount));
  std::vector<double> coef(swapped.sv_coef.begin() + static_cast<std::ptrdiff_t>(n0), swapped.sv_coef.end());
  coef.insert(coef.end(), swapped.sv_coef.begin(), swapped.sv_coef.begin() + static_cast<std::ptrdiff_t>(n0));
  for (double& c : coef) c = -c;
  swapped.support_vectors = sv;
  swapped.sv_coef = coef;
  swapped.labels = {-1, 1};
  swapped.sv_counts = {swapped.sv_counts[1], swapped.sv_counts[0]};
  swapped.rho = -swapped.rho;
  swapped.prob_b = -swapped.prob_b;
  const Model reordered(std::move(swapped));
  for (const Sample& s : toy_samples(40, 6)) {
    EXPECT_NEAR(reordered.predict_probability(s.features), model.predict_probability(s.features), 1e-9);
    EXPECT_NEAR(reordered.reference_probability(s.features), model.reference_probability(s.features), 1e-9);
    EXPECT_NEAR(reordered.decision_value(s.features), model.decision_value(s.features), 1e-9);
  }
}

TEST(SvmClassifierTest, StoresTrainingRangesAndAppliesThemAtPrediction) {
  const std::vector<Sample> samples = toy_samples(60, 7);
  const Model model = train_svm(samples, SvmOptions{}, 1);
  for (std::size_t j = 0; j < kFeatureCount; ++j) {
    float lo = samples[0].features[j], hi = lo;
    for (const Sample& s : samples) {
      lo = std::min(lo, s.features[j]);
      hi = std::max(hi, s.features[j]);
    }
    EXPECT_EQ(model.data().scaling.min[j], lo);
    EXPECT_EQ(model.data().scaling.max[j], hi);
  }
  // Support vectors are stored scaled: every component of a training sample is within [-1, 1].
  for (double v : model.data().support_vectors) {
    EXPECT_GE(v, -1.0);
    EXPECT_LE(v, 1.0);
  }
}

TEST(SvmClassifierTest, ConstantFeatureIsIgnoredAtPrediction) {
  std::vector<Sample> samples = toy_samples(60, 8);
  for (Sample& s : samples) s.features[40] = 7.0f;
  const Model model = train_svm(samples, SvmOptions{}, 1);
  FeatureVector x = samples[0].features;
  const double p = model.predict_probability(x);
  x[40] = 1e6f;
  EXPECT_DOUBLE_EQ(model.predict_probability(x), p);
}

TEST(SvmClassifierTest, RefusesDegenerateTrainingSets) {
  EXPECT_THROW(train_svm({}, SvmOptions{}, 1), TrainingError);
  std::vector<Sample> positives_only = toy_samples(10, 9);
  positives_only.erase(std::remove_if(positives_only.begin(), positives_only.end(),
                                      [](const Sample& s) { return s.label != 1; }),
                       positives_only.end());
  EXPECT_THROW(train_svm(positives_only, SvmOptions{}, 1), TrainingError);
  std::vector<Sample> with_nan = toy_samples(10, 9);
  with_nan[3].features[5] = std::nanf("");
  EXPECT_THROW(train_svm(with_nan, SvmOptions{}, 1), TrainingError);
  std::vector<Sample> bad_label = toy_samples(10, 9);
  bad_label[2].label = 0;
  EXPECT_THROW(train_svm(bad_label, SvmOptions{}, 1), TrainingError);
  SvmOptions bad_c;
  bad_c.c = -1.0;
  EXPECT_THROW(train_svm(toy_samples(10, 9), bad_c, 1), TrainingError);
}

TEST(SvmClassifierTest, TwoTrainingsOnTheSameSamplesGiveByteIdenticalModelFiles) {
  // Overlapping classes so Platt scaling's rand()-shuffled folds matter.
  const std::vector<Sample> samples = toy_samples(300, 10, 1, 0.3f);
  const std::vector<std::uint8_t> a = serialize(train_svm(samples, SvmOptions{}, 2));
  std::srand(12345);  // someone else using rand() in between must not matter
  (void)std::rand();
  const std::vector<std::uint8_t> b = serialize(train_svm(samples, SvmOptions{}, 2));
  EXPECT_EQ(a, b);
  SvmOptions other_seed;
  other_seed.random_seed = 99;
  EXPECT_NE(serialize(train_svm(samples, other_seed, 2)), a);
}

TEST(SvmClassifierTest, GridSearchChoosesAPairOnTheGrid) {
  SvmOptions options;
  options.grid.enabled = true;
  options.grid.log2_c_min = -1;
  options.grid.log2_c_max = 3;
  options.grid.log2_gamma_min = -7;
  options.grid.log2_gamma_max = -3;
  const std::vector<Sample> samples = toy_samples(80, 11);
  const GridSearchResult best = grid_search(samples, options);
  EXPECT_GT(best.accuracy, 0.9);
  const double log2_c = std::log2(best.c);
  const double log2_gamma = std::log2(best.gamma);
  EXPECT_NEAR(log2_c, std::round(log2_c), 1e-9);
  EXPECT_GE(log2_c, -1.0);
  EXPECT_LE(log2_c, 3.0);
  EXPECT_GE(log2_gamma, -7.0);
  EXPECT_LE(log2_gamma, -3.0);
  const Model model = train_svm(samples, options, 1);
  EXPECT_EQ(model.data().c, best.c);
  EXPECT_EQ(model.data().gamma, best.gamma);
}

TEST(SvmClassifierTest, ConcurrentPredictionsEqualSequentialOnes) {
  const Model model = train_svm(toy_samples(200, 12, 1, 0.5f), SvmOptions{}, 1);
  const std::vector<Sample> queries = toy_samples(500, 13);
  std::vector<double> expected;
  for (const Sample& q : queries) expected.push_back(model.predict_probability(q.features));
  std::vector<std::vector<double>> got(4, std::vector<double>(queries.size()));
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < got.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int round = 0; round < 5; ++round) {
        for (std::size_t i = 0; i < queries.size(); ++i) got[t][i] = model.predict_probability(queries[i].features);
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (const auto& g : got) EXPECT_EQ(g, expected);
}

}  // namespace
}  // namespace motl
