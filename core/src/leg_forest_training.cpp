// Random-forest training for the leg classifier (leg_classifier.hpp documents the algorithm).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

#include "motl/core/leg_classifier.hpp"
#include "motl/core/splitmix64.hpp"

namespace motl {
namespace {

// Order-preserving map of a float onto an unsigned key (−0 is folded into +0 by the caller).
std::uint32_t sortable(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return (u & 0x80000000U) != 0 ? ~u : (u | 0x80000000U);
}
float from_sortable(std::uint32_t s) {
  const std::uint32_t u = (s & 0x80000000U) != 0 ? (s & 0x7FFFFFFFU) : ~s;
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

// Uniform in [0, n) (the modulo bias is below 2^-40 for any training set that fits in memory).
std::uint32_t uniform(std::uint64_t& state, std::uint64_t n) { return static_cast<std::uint32_t>(splitmix64(state) % n); }

class TreeBuilder {
 public:
  TreeBuilder(const std::vector<LegFeatureVector>& x, const std::vector<std::uint8_t>& y, const double (&weight)[2],
              const LegForestOptions& options, LegForestData& out)
      : x_(x), y_(y), weight_{weight[0], weight[1]}, options_(options), out_(out),
        nodes_((std::size_t{1} << options.max_depth) - 1) {}

  void build(std::uint32_t tree, std::uint64_t state) {
    state_ = state;
    node_base_ = tree * nodes_;
    leaf_base_ = tree * (nodes_ + 1);
    // Bootstrap: N draws with replacement.
    const std::size_t n = x_.size();
    draws_.resize(n);
    for (std::size_t i = 0; i < n; ++i) draws_[i] = uniform(state_, n);
    grow(0, 0, draws_.data(), draws_.data() + n);
  }

 private:
  void grow(std::size_t node, std::uint32_t level, std::uint32_t* begin, std::uint32_t* end) {
    std::size_t count[2] = {0, 0};
    for (const std::uint32_t* i = begin; i != end; ++i) ++count[y_[*i] != 0 ? 1 : 0];
    const double w0 = static_cast<double>(count[0]) * weight_[0];
    const double w1 = static_cast<double>(count[1]) * weight_[1];
    const auto size = static_cast<std::size_t>(end - begin);
    if (level >= options_.max_depth || size < options_.min_samples_split || count[0] == 0 || count[1] == 0) {
      return leaf(node, level, w1 > w0);
    }
    // features_per_split distinct features: a partial Fisher-Yates shuffle.
    std::array<std::uint8_t, kLegFeatureCount> order;
    std::iota(order.begin(), order.end(), std::uint8_t{0});
    for (std::uint32_t k = 0; k < options_.features_per_split; ++k) {
      std::swap(order[k], order[k + uniform(state_, kLegFeatureCount - k)]);
    }
    // Gini: the split maximising Σ_children (W_leg² + W_not²) / W_child (OpenCV's criterion;
    // equivalent to the largest decrease of weighted Gini impurity).
    const double parent = (w0 * w0 + w1 * w1) / (w0 + w1);
    double best = parent * (1.0 + 1e-12);
    int best_feature = -1;
    float best_threshold = 0.0f;
    for (std::uint32_t k = 0; k < options_.features_per_split; ++k) {
      const std::uint8_t f = order[k];
      keys_.resize(size);
      for (std::size_t j = 0; j < size; ++j) {
        const std::uint32_t i = begin[j];
        const float v = x_[i][f] == 0.0f ? 0.0f : x_[i][f];
        keys_[j] = (static_cast<std::uint64_t>(sortable(v)) << 32) | (y_[i] != 0 ? 1U : 0U);
      }
      std::sort(keys_.begin(), keys_.end());
      std::size_t left[2] = {0, 0};
      for (std::size_t j = 0; j + 1 < size; ++j) {
        ++left[keys_[j] & 1U];
        const std::uint32_t a = static_cast<std::uint32_t>(keys_[j] >> 32);
        const std::uint32_t b = static_cast<std::uint32_t>(keys_[j + 1] >> 32);
        if (a == b) continue;
        const double l0 = static_cast<double>(left[0]) * weight_[0];
        const double l1 = static_cast<double>(left[1]) * weight_[1];
        const double r0 = w0 - l0;
        const double r1 = w1 - l1;
        if (l0 + l1 <= 0.0 || r0 + r1 <= 0.0) continue;
        const double score = (l0 * l0 + l1 * l1) / (l0 + l1) + (r0 * r0 + r1 * r1) / (r0 + r1);
        if (score > best) {
          best = score;
          best_feature = f;
          // Midpoint between the two values; x <= threshold goes left.
          const double va = from_sortable(a);
          const double vb = from_sortable(b);
          auto t = static_cast<float>(0.5 * (va + vb));
          if (!(t < static_cast<float>(vb)) || t < static_cast<float>(va)) t = static_cast<float>(va);
          best_threshold = t;
        }
      }
    }
    if (best_feature < 0) return leaf(node, level, w1 > w0);
    const auto f = static_cast<std::size_t>(best_feature);
    std::uint32_t* middle =
        std::partition(begin, end, [&](std::uint32_t i) { return !(x_[i][f] > best_threshold); });
    if (middle == begin || middle == end) return leaf(node, level, w1 > w0);
    out_.feature[node_base_ + node] = static_cast<std::uint8_t>(f);
    out_.threshold[node_base_ + node] = best_threshold;
    grow(2 * node + 1, level + 1, begin, middle);
    grow(2 * node + 2, level + 1, middle, end);
  }

  // A leaf above the last level: its node and the nodes below stay "always left" (threshold
  // +inf), so the vote goes to the leftmost leaf under it.
  void leaf(std::size_t node, std::uint32_t level, bool is_leg) {
    for (std::uint32_t l = level; l < options_.max_depth; ++l) node = 2 * node + 1;
    out_.vote[leaf_base_ + (node - nodes_)] = is_leg ? 1 : 0;
  }

  const std::vector<LegFeatureVector>& x_;
  const std::vector<std::uint8_t>& y_;
  const double weight_[2];
  const LegForestOptions& options_;
  LegForestData& out_;
  const std::size_t nodes_;
  std::size_t node_base_ = 0;
  std::size_t leaf_base_ = 0;
  std::uint64_t state_ = 0;
  std::vector<std::uint32_t> draws_;
  std::vector<std::uint64_t> keys_;
};

}  // namespace

LegForest train_leg_forest(const std::vector<LegFeatureVector>& features, const std::vector<std::uint8_t>& is_leg,
                           const LegForestOptions& options, const std::function<void(std::uint32_t)>& on_tree) {
  auto fail = [](const std::string& why) { throw std::invalid_argument("train_leg_forest: " + why); };
  if (features.empty()) fail("no training samples");
  if (features.size() != is_leg.size()) fail("features and labels differ in number");
  if (features.size() > std::numeric_limits<std::uint32_t>::max()) fail("too many samples");
  if (options.tree_count < 1 || options.tree_count > kMaxLegTrees) fail("tree_count out of range");
  if (options.max_depth < 1 || options.max_depth > kMaxLegTreeDepth) fail("max_depth out of range");
  if (options.features_per_split < 1 || options.features_per_split > kLegFeatureCount) {
    fail("features_per_split out of range");
  }
  for (const LegFeatureVector& v : features) {
    for (float x : v) {
      if (std::isnan(x)) fail("NaN feature");
    }
  }
  std::uint64_t positives = 0;
  for (std::uint8_t y : is_leg) positives += y != 0 ? 1 : 0;
  const std::uint64_t negatives = features.size() - positives;
  // Priors {1, 1}: each class weighs 1/2 in total.
  const double weight[2] = {negatives > 0 ? 0.5 / static_cast<double>(negatives) : 0.0,
                            positives > 0 ? 0.5 / static_cast<double>(positives) : 0.0};

  LegForestData d;
  d.depth = options.max_depth;
  d.tree_count = options.tree_count;
  d.seed = options.seed;
  d.positives = positives;
  d.negatives = negatives;
  d.min_samples_split = options.min_samples_split;
  d.features_per_split = options.features_per_split;
  const std::size_t nodes = (std::size_t{1} << d.depth) - 1;
  d.feature.assign(d.tree_count * nodes, 0);
  d.threshold.assign(d.tree_count * nodes, std::numeric_limits<float>::infinity());
  d.vote.assign(d.tree_count * (nodes + 1), 0);
  TreeBuilder builder(features, is_leg, weight, options, d);
  for (std::uint32_t t = 0; t < d.tree_count; ++t) {
    // Tree t's own stream: splitmix64 of (seed, t).
    std::uint64_t mix = options.seed ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(t) + 1));
    builder.build(t, splitmix64(mix));
    if (on_tree) on_tree(t + 1);
  }
  return LegForest(std::move(d));
}

}  // namespace motl
