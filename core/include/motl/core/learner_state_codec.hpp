#pragma once
// The sample store format: the whole LearnerState in one versioned, checksummed file (the same
// 40-byte envelope as model files: magic "MOTLSMP\0", version, feature definition id, feature
// count, iteration, payload length, payload CRC-32, header CRC-32). It is rewritten whole and
// atomically (daemon/ model_store), so there is no torn tail to tolerate: a file is either
// entirely valid or refused.
//
// Payload, little-endian: u8 halted, u64 positives_seen, negatives_seen, batch_positives,
// batch_negatives, rng_state, u64 counts of positives, negatives, validation, stability; the
// samples (f32 features[61], i8 label, i64 stamp_ns, u64 source_id, 541 bytes each) in that
// order; f64 stability[].
// Pure functions, thread-safe.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/batch_learner.hpp"

namespace motl {

inline constexpr std::uint32_t kSampleStoreFormatVersion = 1;

class SampleStoreFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::vector<std::uint8_t> serialize_learner_state(const LearnerState& state);
// Validates the envelope, the counts against the length, and every sample (label +/-1, finite
// features); throws SampleStoreFormatError naming the problem.
LearnerState deserialize_learner_state(const std::vector<std::uint8_t>& bytes);

}  // namespace motl
