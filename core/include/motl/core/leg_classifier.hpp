#pragma once
// The leg classifier: a random forest over the 14 leg features (leg_features.hpp), as the ROS
// leg_detector trains it with OpenCV's CvRTrees (train_leg_detector.cpp): 100 trees, depth 8,
// at least 20 samples to split a node, 5 features drawn at random for each split, Gini impurity,
// class priors {1, 1}. P(leg) = the fraction of trees voting "leg" (predict_prob of OpenCV 2 and
// the getVotes() fix of the kinetic branch; melodic's 0.5 − sum/ntrees is not reproduced).
//
// Training, as CvRTrees grows each tree:
// - Each tree sees a bootstrap sample: N draws with replacement from the N training samples.
// - Priors {1, 1}: OpenCV weighs every sample of class c by prior_c / N_c, so both classes carry
//   the same total weight however unbalanced the set (scans hold far more non-leg segments).
// - A node is split while its depth is below max_depth (root depth 0, so a tree has at most
//   max_depth levels of splits), it holds at least min_samples_split bootstrap draws and both
//   classes; for each split, features_per_split distinct features are drawn, and the threshold
//   of the largest weighted-Gini decrease among them is taken (midpoint between consecutive
//   distinct values; x <= threshold goes left). No split with a positive decrease: a leaf.
// - A leaf votes for the class of larger weight in it (ties: not leg).
// - Randomness: splitmix64 (splitmix64.hpp) from options.seed; tree t draws from its own stream
//   seeded by splitmix64 of seed and t, so the same seed and data give the same forest, bit
//   for bit, on every platform.
// Trees are stored complete (2^depth − 1 decision nodes in heap order, 2^depth leaf votes), a
// leaf above the last level being a chain of "always left" nodes: prediction is depth
// comparisons per tree without branches on the tree's shape.
//
// Model file (little-endian; CRC-32 as zlib's crc32):
//    0  char[8] magic "MOTLLEGS"
//    8  u32 format version (kLegModelFormatVersion)
//   12  u32 feature definition id (kLegFeatureDefinitionId)
//   16  u32 feature count (14)
//   20  u32 tree count (1..kMaxLegTrees)
//   24  u32 depth (1..kMaxLegTreeDepth)
//   28  u64 payload length in bytes
//   36  u32 CRC-32 of the payload
//   40  u32 CRC-32 of bytes 0..39 (the header)
//   44  payload: u64 seed, u64 positives, u64 negatives, u32 min_samples_split,
//       u32 features_per_split, then per tree: u8 feature[2^d − 1], f32 threshold[2^d − 1],
//       u8 vote[2^d] (1 = leg)
//
// Thread-safety: a LegForest is immutable after construction; probability() may be called
// from any number of threads. Share it as std::shared_ptr<const LegForest>.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "motl/core/leg_features.hpp"

namespace motl {

struct LegForestOptions {
  std::uint32_t tree_count = 100;       // term_crit (CV_TERMCRIT_ITER, 100, ...)
  std::uint32_t max_depth = 8;          // max_depth
  std::uint32_t min_samples_split = 20;  // min_sample_count
  std::uint32_t features_per_split = 5;  // nactive_vars
  std::uint64_t seed = 1;
};

inline constexpr std::uint32_t kLegModelFormatVersion = 1;
inline constexpr std::size_t kLegModelHeaderBytes = 44;
inline constexpr std::uint32_t kMaxLegTrees = 10'000;
inline constexpr std::uint32_t kMaxLegTreeDepth = 16;

// Every reason a leg model file is refused; what() says which.
class LegModelFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The parts of a forest, in the file's layout. Tree t's nodes are at [t·(2^d − 1), ...), its
// leaves at [t·2^d, ...). Node i's children are 2i+1 and 2i+2; after d steps, node index
// − (2^d − 1) is the leaf.
struct LegForestData {
  std::uint32_t depth = 0;
  std::uint32_t tree_count = 0;
  std::uint64_t seed = 0;
  std::uint64_t positives = 0;  // training-set composition, for audits
  std::uint64_t negatives = 0;
  std::uint32_t min_samples_split = 0;
  std::uint32_t features_per_split = 0;
  std::vector<std::uint8_t> feature;   // per node, < kLegFeatureCount
  std::vector<float> threshold;        // per node, not NaN
  std::vector<std::uint8_t> vote;      // per leaf, 0 or 1
};

class LegForest {
 public:
  // Throws std::invalid_argument when the data is inconsistent (sizes, feature indices, NaN
  // thresholds, votes other than 0/1, depth or tree count out of range).
  explicit LegForest(LegForestData data);

  // Fraction of trees voting "leg", in [0, 1]. Features must not be NaN (leg_features never
  // gives NaN); a NaN goes left at every node.
  double probability(const LegFeatureVector& x) const;
  // The same for count vectors at once (faster: the trees' memory is walked once per batch).
  void probabilities(const LegFeatureVector* x, std::size_t count, double* out) const;

  const LegForestData& data() const { return data_; }
  std::uint32_t tree_count() const { return data_.tree_count; }

 private:
  LegForestData data_;
};

// Trains a forest. `is_leg[i]` labels `features[i]`. Throws std::invalid_argument for an empty
// set, mismatched sizes, options out of range (tree_count 1..kMaxLegTrees, max_depth
// 1..kMaxLegTreeDepth, features_per_split 1..14) or a NaN feature. A set of one class gives a
// forest that always answers that class. Deterministic (see above).
// `on_tree`, when set, is called after each tree with the number of trees built so far (progress
// reports; it must not throw).
LegForest train_leg_forest(const std::vector<LegFeatureVector>& features, const std::vector<std::uint8_t>& is_leg,
                           const LegForestOptions& options,
                           const std::function<void(std::uint32_t trees_done)>& on_tree = {});

// Model files. serialize() of a forest read by deserialize() gives the same bytes.
std::vector<std::uint8_t> serialize(const LegForest& forest);
// Checks size, magic, header CRC, version, feature definition and count, tree count and depth,
// payload length and CRC, then every node; throws LegModelFormatError naming the first failure.
LegForest deserialize_leg_forest(const std::vector<std::uint8_t>& bytes);

}  // namespace motl
