#pragma once
// One SVM training handed to another process (motld's training process, motl-train): the
// samples, the SVM options and the iteration, in the same 40-byte envelope as model files
// (magic "MOTLJOB\0", version, feature definition id, feature count, iteration, payload length,
// payload CRC-32, header CRC-32). Written by motld, read by motl-train on its standard input.
//
// Payload, little-endian: f64 C, f64 gamma, f64 cache_size_mb, f64 eps, u8 shrinking,
// u32 random_seed, u8 grid enabled, i32 grid folds, f64 log2 C min/max/step, f64 log2 gamma
// min/max/step, u64 sample count, then the samples (f32 features[61], i8 label), in order:
// libsvm's result depends on it.
// Pure functions, thread-safe.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/detection.hpp"
#include "motl/core/svm_training.hpp"

namespace motl {

inline constexpr std::uint32_t kTrainingRequestFormatVersion = 1;

struct TrainingRequest {
  std::vector<Sample> samples;  // features and label only cross (stamps and ids stay behind)
  SvmOptions svm;
  std::uint32_t iteration = 0;
};

class TrainingRequestFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::vector<std::uint8_t> serialize_training_request(const std::vector<Sample>& samples, const SvmOptions& svm,
                                                     std::uint32_t iteration);
// Validates the envelope, the count against the length and every sample (label +/-1, finite
// features) and option (finite, positive where libsvm needs it); throws
// TrainingRequestFormatError naming the problem.
TrainingRequest deserialize_training_request(const std::vector<std::uint8_t>& bytes);

}  // namespace motl
