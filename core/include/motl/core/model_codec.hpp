#pragma once
// The model file format: a versioned, checksummed envelope around the classifier, written by
// MOTL itself (never libsvm's svm_save_model: it calls setlocale and its loader accepts
// truncated files, reference/reliability-and-performance.md §4.4).
//
// Layout, little-endian:
//   0  char[8] magic "MOTLSVM\0"
//   8  u32 format version (kModelFormatVersion)
//  12  u32 feature definition id (must equal kFeatureDefinitionId)
//  16  u32 feature count (61)
//  20  u32 learning iteration
//  24  u64 payload length in bytes
//  32  u32 CRC-32 of the payload
//  36  u32 CRC-32 of bytes 0..35 (the header)
//  40  payload: u64 positives, u64 negatives, f64 C, f64 gamma, f32 min[61], f32 max[61],
//      i32 labels[2], i32 sv_counts[2], f64 rho, f64 probA, f64 probB,
//      f64 sv_coef[l], f64 support_vectors[l * 61]   (l = sv_counts[0] + sv_counts[1])
// Pure functions, thread-safe.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/svm_model.hpp"

namespace motl {

inline constexpr std::uint32_t kModelFormatVersion = 1;
inline constexpr std::size_t kModelHeaderBytes = 40;
// Far above anything a 4,200-sample training set gives; refuses absurd counts before allocating.
inline constexpr std::int32_t kMaxSupportVectors = 1'000'000;

// Every reason a model file is refused; what() names it (truncation, checksum, magic, version,
// feature definition, counts, or an invalid model).
class ModelFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::vector<std::uint8_t> serialize(const Model& model);
// Validates everything before building the Model; throws ModelFormatError.
Model deserialize(const std::vector<std::uint8_t>& bytes);

}  // namespace motl
