// The leg classifier: random-forest training, prediction and the model file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "binary_codec.hpp"  // core/src: to craft files with valid checksums
#include "motl/core/leg_classifier.hpp"

namespace motl {
namespace {

struct Toy {
  std::vector<LegFeatureVector> x;
  std::vector<std::uint8_t> y;
};

// Legs: radius (feature 7) in [0.04, 0.08] m, width (4) in [0.05, 0.15]; the rest: radius in
// [0.15, 1], width in [0.1, 1]. Every other feature is noise of the same distribution for both.
// `leg_fraction` sets the class balance.
Toy toy(std::size_t n, std::uint32_t seed, double leg_fraction = 0.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Toy t;
  for (std::size_t i = 0; i < n; ++i) {
    LegFeatureVector v;
    for (float& f : v) f = u(rng);
    const bool leg = u(rng) < leg_fraction;
    v[kLegRadius] = leg ? 0.04f + 0.04f * u(rng) : 0.15f + 0.85f * u(rng);
    v[kLegWidth] = leg ? 0.05f + 0.1f * u(rng) : 0.1f + 0.9f * u(rng);
    t.x.push_back(v);
    t.y.push_back(leg ? 1 : 0);
  }
  return t;
}

double accuracy(const LegForest& forest, const Toy& t) {
  std::size_t right = 0;
  for (std::size_t i = 0; i < t.x.size(); ++i) right += (forest.probability(t.x[i]) >= 0.5) == (t.y[i] != 0);
  return static_cast<double>(right) / static_cast<double>(t.x.size());
}

LegForestOptions small_options(std::uint64_t seed = 3) {
  LegForestOptions o;
  o.tree_count = 12;
  o.max_depth = 4;
  o.seed = seed;
  return o;
}

const LegForest& small_forest() {
  static const LegForest forest = [] {
    const Toy t = toy(400, 11);
    return train_leg_forest(t.x, t.y, small_options());
  }();
  return forest;
}

void set_u32(std::vector<std::uint8_t>& bytes, std::size_t offset, std::uint32_t v) {
  std::memcpy(bytes.data() + offset, &v, 4);
}
void reseal(std::vector<std::uint8_t>& bytes) {
  set_u32(bytes, 36, detail::crc32(bytes.data() + kLegModelHeaderBytes, bytes.size() - kLegModelHeaderBytes));
  set_u32(bytes, 40, detail::crc32(bytes.data(), 40));
}
std::string refusal(const std::vector<std::uint8_t>& bytes) {
  try {
    deserialize_leg_forest(bytes);
  } catch (const LegModelFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(LegForestTest, LearnsASeparableProblemWithTheOriginalParameters) {
  const Toy train = toy(3000, 1);
  const LegForest forest = train_leg_forest(train.x, train.y, LegForestOptions{});
  EXPECT_EQ(forest.tree_count(), 100u);
  EXPECT_EQ(forest.data().depth, 8u);
  EXPECT_EQ(forest.data().positives + forest.data().negatives, 3000u);
  const Toy test = toy(2000, 2);
  EXPECT_GE(accuracy(forest, test), 0.985);
  // Far from the boundary every tree agrees.
  LegFeatureVector leg = test.x[0], wall = test.x[0];
  leg[kLegRadius] = 0.06f;
  leg[kLegWidth] = 0.07f;
  wall[kLegRadius] = 0.8f;
  wall[kLegWidth] = 0.9f;
  EXPECT_GE(forest.probability(leg), 0.95);
  EXPECT_LE(forest.probability(wall), 0.05);
}

TEST(LegForestTest, BalancesTheClassesAsPriorsOneOne) {
  // 2% legs, and one non-leg in ten drawn exactly like a leg: in the legs' region non-legs
  // outnumber legs about 5 to 1. Unweighted, a forest calls that region "not leg"; with
  // OpenCV's priors {1, 1} each class weighs the same in total (a leg ~49 non-legs), so the
  // region is "leg" and the legs are found.
  Toy train = toy(5000, 5, 0.02);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  // Only radius and width carry information here (the others are constant), so every split
  // is spent on the region.
  auto keep_shape = [](Toy& t) {
    for (LegFeatureVector& v : t.x) {
      for (std::size_t k = 0; k < kLegFeatureCount; ++k) {
        if (k != kLegRadius && k != kLegWidth) v[k] = 0.0f;
      }
    }
  };
  keep_shape(train);
  for (std::size_t i = 0; i < train.x.size(); ++i) {
    if (train.y[i] == 0 && i % 10 == 0) {
      train.x[i][kLegRadius] = 0.04f + 0.04f * u(rng);
      train.x[i][kLegWidth] = 0.05f + 0.1f * u(rng);
    }
  }
  const LegForest forest = train_leg_forest(train.x, train.y, LegForestOptions{});
  Toy test = toy(4000, 6, 0.5);
  keep_shape(test);
  std::size_t legs = 0, found = 0;
  for (std::size_t i = 0; i < test.x.size(); ++i) {
    if (test.y[i] == 0) continue;
    ++legs;
    found += forest.probability(test.x[i]) >= 0.5;
  }
  EXPECT_GE(static_cast<double>(found) / static_cast<double>(legs), 0.9);
}

TEST(LegForestTest, SameSeedSameForestOtherSeedDiffers) {
  const Toy t = toy(400, 11);
  const std::vector<std::uint8_t> a = serialize(train_leg_forest(t.x, t.y, small_options(3)));
  const std::vector<std::uint8_t> b = serialize(train_leg_forest(t.x, t.y, small_options(3)));
  const std::vector<std::uint8_t> c = serialize(train_leg_forest(t.x, t.y, small_options(4)));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(LegForestTest, ProbabilityIsTheFractionOfTreesVotingLeg) {
  // A hand-made forest of 4 stumps on the radius: thresholds 0.1, 0.2, 0.3, 0.4, leg below.
  LegForestData d;
  d.depth = 1;
  d.tree_count = 4;
  for (float t : {0.1f, 0.2f, 0.3f, 0.4f}) {
    d.feature.push_back(static_cast<std::uint8_t>(kLegRadius));
    d.threshold.push_back(t);
    d.vote.push_back(1);  // left: x <= t
    d.vote.push_back(0);
  }
  const LegForest forest(d);
  LegFeatureVector x{};
  for (auto [radius, p] : {std::pair{0.05f, 1.0}, {0.15f, 0.75}, {0.25f, 0.5}, {0.35f, 0.25}, {0.45f, 0.0}, {0.2f, 0.75}}) {
    x[kLegRadius] = radius;
    EXPECT_DOUBLE_EQ(forest.probability(x), p) << radius;
  }
  // The batch gives the same, across batch boundaries.
  std::vector<LegFeatureVector> many(150, x);
  for (std::size_t i = 0; i < many.size(); ++i) many[i][kLegRadius] = 0.005f * static_cast<float>(i);
  std::vector<double> out(many.size());
  forest.probabilities(many.data(), many.size(), out.data());
  for (std::size_t i = 0; i < many.size(); ++i) EXPECT_EQ(out[i], forest.probability(many[i]));
}

TEST(LegForestTest, OneClassGivesAConstantAnswer) {
  Toy t = toy(200, 9);
  std::fill(t.y.begin(), t.y.end(), 1);
  const LegForest forest = train_leg_forest(t.x, t.y, small_options());
  EXPECT_EQ(forest.probability(t.x[0]), 1.0);
  std::fill(t.y.begin(), t.y.end(), 0);
  EXPECT_EQ(train_leg_forest(t.x, t.y, small_options()).probability(t.x[0]), 0.0);
}

TEST(LegForestTest, RefusesBadTrainingInput) {
  const Toy t = toy(50, 1);
  EXPECT_THROW(train_leg_forest({}, {}, LegForestOptions{}), std::invalid_argument);
  EXPECT_THROW(train_leg_forest(t.x, std::vector<std::uint8_t>(49, 0), LegForestOptions{}), std::invalid_argument);
  Toy nan = t;
  nan.x[3][2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(train_leg_forest(nan.x, nan.y, LegForestOptions{}), std::invalid_argument);
  LegForestOptions o;
  o.features_per_split = 15;
  EXPECT_THROW(train_leg_forest(t.x, t.y, o), std::invalid_argument);
  o = LegForestOptions{};
  o.max_depth = 0;
  EXPECT_THROW(train_leg_forest(t.x, t.y, o), std::invalid_argument);
}

TEST(LegModelFileTest, RoundTripGivesIdenticalBytesAndPredictions) {
  const std::vector<std::uint8_t> bytes = serialize(small_forest());
  const LegForest copy = deserialize_leg_forest(bytes);
  EXPECT_EQ(serialize(copy), bytes);
  for (const LegFeatureVector& x : toy(100, 12).x) EXPECT_EQ(copy.probability(x), small_forest().probability(x));
  EXPECT_EQ(copy.data().seed, 3u);
  EXPECT_EQ(copy.data().min_samples_split, 20u);
}

TEST(LegModelFileTest, RefusesTheFileTruncatedAtEveryOffsetOrPadded) {
  const std::vector<std::uint8_t> bytes = serialize(small_forest());
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
    EXPECT_THROW(deserialize_leg_forest(cut), LegModelFormatError) << "size " << size;
  }
  std::vector<std::uint8_t> padded = bytes;
  padded.push_back(0);
  EXPECT_NE(refusal(padded).find("truncated or padded"), std::string::npos) << refusal(padded);
}

TEST(LegModelFileTest, RefusesEveryFlippedByte) {
  const std::vector<std::uint8_t> bytes = serialize(small_forest());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::vector<std::uint8_t> bad = bytes;
    bad[i] ^= 0x10;
    EXPECT_THROW(deserialize_leg_forest(bad), LegModelFormatError) << "byte " << i;
  }
}

TEST(LegModelFileTest, NamesWhatIsWrong) {
  const std::vector<std::uint8_t> good = serialize(small_forest());
  std::vector<std::uint8_t> bad = good;
  bad[0] = 'X';
  EXPECT_NE(refusal(bad).find("magic"), std::string::npos);
  bad = good;
  bad[50] ^= 1;
  EXPECT_NE(refusal(bad).find("payload checksum"), std::string::npos);
  bad = good;
  bad[9] ^= 1;
  EXPECT_NE(refusal(bad).find("header checksum"), std::string::npos);
  bad = good;
  set_u32(bad, 8, kLegModelFormatVersion + 1);
  reseal(bad);
  EXPECT_NE(refusal(bad).find("format version 2"), std::string::npos) << refusal(bad);
  bad = good;
  set_u32(bad, 12, kLegFeatureDefinitionId + 1);
  reseal(bad);
  EXPECT_NE(refusal(bad).find("feature definition"), std::string::npos) << refusal(bad);
  bad = good;
  set_u32(bad, 24, 5);  // depth 5: the payload no longer fits
  reseal(bad);
  EXPECT_NE(refusal(bad).find("does not hold"), std::string::npos) << refusal(bad);
  bad = good;
  set_u32(bad, 20, 0);
  reseal(bad);
  EXPECT_NE(refusal(bad).find("tree count 0"), std::string::npos) << refusal(bad);
  // A node testing a feature that does not exist, behind valid checksums.
  bad = good;
  bad[kLegModelHeaderBytes + 32] = 14;
  reseal(bad);
  EXPECT_NE(refusal(bad).find("feature 14"), std::string::npos) << refusal(bad);
  // A NaN threshold.
  bad = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bad.data() + kLegModelHeaderBytes + 32 + 15, &nan, 4);
  reseal(bad);
  EXPECT_NE(refusal(bad).find("NaN threshold"), std::string::npos) << refusal(bad);
  // A vote that is neither 0 nor 1.
  bad = good;
  bad[kLegModelHeaderBytes + 32 + 15 + 15 * 4] = 2;
  reseal(bad);
  EXPECT_NE(refusal(bad).find("votes 2"), std::string::npos) << refusal(bad);
}

}  // namespace
}  // namespace motl
