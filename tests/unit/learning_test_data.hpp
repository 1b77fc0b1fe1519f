#pragma once
// Toy training sets for the classifier and learner tests: two well-separated Gaussian blobs in
// the 61-D feature space, deterministic for a seed.
#include <cstdint>
#include <random>
#include <vector>

#include "motl/core/detection.hpp"

namespace motl::test {

inline Sample toy_sample(std::int8_t label, std::mt19937& rng, float separation = 3.0f) {
  std::uniform_real_distribution<float> noise(-1.0f, 1.0f);
  Sample s;
  s.label = label;
  for (std::size_t j = 0; j < kFeatureCount; ++j) {
    // Features on very different scales (as cluster features), offset so scaling matters.
    const float scale = j % 2 == 0 ? 100.0f : 0.01f;
    const float centre = j < 10 ? static_cast<float>(label) * separation : 0.0f;
    s.features[j] = scale * (5.0f + centre + noise(rng));
  }
  return s;
}

// `count` samples alternating +1/-1, starting with `first_label`.
inline std::vector<Sample> toy_samples(std::size_t count, std::uint32_t seed, std::int8_t first_label = 1,
                                       float separation = 3.0f) {
  std::mt19937 rng(seed);
  std::vector<Sample> out;
  for (std::size_t i = 0; i < count; ++i) {
    const auto label = static_cast<std::int8_t>(i % 2 == 0 ? first_label : -first_label);
    out.push_back(toy_sample(label, rng, separation));
  }
  return out;
}

}  // namespace motl::test
