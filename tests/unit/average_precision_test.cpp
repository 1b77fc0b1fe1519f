#include <gtest/gtest.h>

#include "motl/core/average_precision.hpp"

namespace motl {
namespace {

TEST(AveragePrecisionTest, PerfectRankingGivesOne) {
  const auto curve = precision_recall_curve({{0.9, true}, {0.8, true}, {0.1, false}}, 2);
  EXPECT_DOUBLE_EQ(average_precision(curve), 1.0);
}

TEST(AveragePrecisionTest, MatchesAHandComputedVocExample) {
  // Ranked: TP, FP, TP, FP, TP with 4 positives (one never detected).
  // Recall steps 0.25 @ P=1, 0.5 @ P=2/3, 0.75 @ P=3/5; envelope keeps them; AP = 0.25·(1 + 2/3 + 3/5).
  const auto curve = precision_recall_curve({{0.5, true}, {0.4, false}, {0.3, true}, {0.2, false}, {0.1, true}}, 4);
  EXPECT_NEAR(average_precision(curve), 0.25 * (1.0 + 2.0 / 3.0 + 3.0 / 5.0), 1e-12);
  ASSERT_EQ(curve.size(), 5u);
  EXPECT_DOUBLE_EQ(curve[4].recall, 0.75);
  EXPECT_DOUBLE_EQ(curve[4].precision, 0.6);
}

TEST(AveragePrecisionTest, EnvelopeLiftsPrecisionDips) {
  // FP first, then two TPs: raw precision 0, 1/2, 2/3; the envelope makes recall 0.5 count 2/3.
  const auto curve = precision_recall_curve({{0.9, false}, {0.8, true}, {0.7, true}}, 2);
  EXPECT_NEAR(average_precision(curve), 2.0 / 3.0, 1e-12);
}

TEST(AveragePrecisionTest, SortsByScoreAndHandlesEmptyInput) {
  const auto curve = precision_recall_curve({{0.1, false}, {0.9, true}}, 1);
  EXPECT_DOUBLE_EQ(average_precision(curve), 1.0);
  EXPECT_DOUBLE_EQ(average_precision(precision_recall_curve({}, 3)), 0.0);
  EXPECT_DOUBLE_EQ(average_precision(precision_recall_curve({{0.5, false}}, 0)), 0.0);
}

}  // namespace
}  // namespace motl
