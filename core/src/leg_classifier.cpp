#include "motl/core/leg_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "binary_codec.hpp"

namespace motl {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'T', 'L', 'L', 'E', 'G', 'S'};

std::size_t nodes_per_tree(std::uint32_t depth) { return (std::size_t{1} << depth) - 1; }
std::size_t leaves_per_tree(std::uint32_t depth) { return std::size_t{1} << depth; }

// Payload bytes of `trees` trees of `depth`.
std::size_t payload_bytes(std::uint32_t trees, std::uint32_t depth) {
  return 8 + 8 + 8 + 4 + 4 + trees * (nodes_per_tree(depth) * (1 + 4) + leaves_per_tree(depth));
}

}  // namespace

LegForest::LegForest(LegForestData data) : data_(std::move(data)) {
  auto fail = [](const std::string& why) { throw std::invalid_argument("leg forest: " + why); };
  if (data_.depth < 1 || data_.depth > kMaxLegTreeDepth) fail("depth " + std::to_string(data_.depth));
  if (data_.tree_count < 1 || data_.tree_count > kMaxLegTrees) fail("tree count " + std::to_string(data_.tree_count));
  const std::size_t nodes = data_.tree_count * nodes_per_tree(data_.depth);
  const std::size_t leaves = data_.tree_count * leaves_per_tree(data_.depth);
  if (data_.feature.size() != nodes || data_.threshold.size() != nodes || data_.vote.size() != leaves) {
    fail("array sizes do not match " + std::to_string(data_.tree_count) + " trees of depth " +
         std::to_string(data_.depth));
  }
  for (std::size_t i = 0; i < nodes; ++i) {
    if (data_.feature[i] >= kLegFeatureCount) fail("node " + std::to_string(i) + " tests feature " +
                                                   std::to_string(data_.feature[i]));
    if (std::isnan(data_.threshold[i])) fail("node " + std::to_string(i) + " has a NaN threshold");
  }
  for (std::size_t i = 0; i < leaves; ++i) {
    if (data_.vote[i] > 1) fail("leaf " + std::to_string(i) + " votes " + std::to_string(data_.vote[i]));
  }
}

double LegForest::probability(const LegFeatureVector& x) const {
  double p = 0.0;
  probabilities(&x, 1, &p);
  return p;
}

void LegForest::probabilities(const LegFeatureVector* x, std::size_t count, double* out) const {
  const std::uint32_t depth = data_.depth;
  const std::size_t nodes = nodes_per_tree(depth);
  const std::size_t leaves = leaves_per_tree(depth);
  // Votes counted per vector; trees outer so that each tree's nodes stay in cache while every
  // vector walks it (the walks of different vectors are independent, so they overlap).
  constexpr std::size_t kBatch = 64;
  std::uint32_t votes[kBatch];
  for (std::size_t start = 0; start < count; start += kBatch) {
    const std::size_t n = std::min(kBatch, count - start);
    std::fill(votes, votes + n, 0U);
    for (std::uint32_t t = 0; t < data_.tree_count; ++t) {
      const std::uint8_t* feature = data_.feature.data() + t * nodes;
      const float* threshold = data_.threshold.data() + t * nodes;
      const std::uint8_t* vote = data_.vote.data() + t * leaves;
      for (std::size_t s = 0; s < n; ++s) {
        const float* v = x[start + s].data();
        std::size_t i = 0;
        for (std::uint32_t d = 0; d < depth; ++d) {
          i = 2 * i + 1 + static_cast<std::size_t>(v[feature[i]] > threshold[i]);
        }
        votes[s] += vote[i - nodes];
      }
    }
    for (std::size_t s = 0; s < n; ++s) {
      out[start + s] = static_cast<double>(votes[s]) / static_cast<double>(data_.tree_count);
    }
  }
}

std::vector<std::uint8_t> serialize(const LegForest& forest) {
  const LegForestData& d = forest.data();
  detail::ByteWriter payload;
  payload.u64(d.seed);
  payload.u64(d.positives);
  payload.u64(d.negatives);
  payload.u32(d.min_samples_split);
  payload.u32(d.features_per_split);
  const std::size_t nodes = nodes_per_tree(d.depth);
  const std::size_t leaves = leaves_per_tree(d.depth);
  for (std::uint32_t t = 0; t < d.tree_count; ++t) {
    payload.raw(d.feature.data() + t * nodes, nodes);
    for (std::size_t i = 0; i < nodes; ++i) payload.f32(d.threshold[t * nodes + i]);
    payload.raw(d.vote.data() + t * leaves, leaves);
  }
  const std::vector<std::uint8_t>& body = payload.bytes();
  detail::ByteWriter out;
  out.raw(kMagic, sizeof kMagic);
  out.u32(kLegModelFormatVersion);
  out.u32(kLegFeatureDefinitionId);
  out.u32(static_cast<std::uint32_t>(kLegFeatureCount));
  out.u32(d.tree_count);
  out.u32(d.depth);
  out.u64(body.size());
  out.u32(detail::crc32(body.data(), body.size()));
  out.u32(detail::crc32(out.bytes().data(), out.bytes().size()));
  out.raw(body.data(), body.size());
  return std::move(out.bytes());
}

LegForest deserialize_leg_forest(const std::vector<std::uint8_t>& bytes) {
  auto fail = [](const std::string& why) { throw LegModelFormatError("leg model file refused: " + why); };
  if (bytes.size() < kLegModelHeaderBytes) {
    fail("truncated: " + std::to_string(bytes.size()) + " bytes, the header alone is " +
         std::to_string(kLegModelHeaderBytes));
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) fail("wrong magic (not a MOTL leg model)");
  try {
    detail::ByteReader h(bytes.data() + sizeof kMagic, kLegModelHeaderBytes - sizeof kMagic);
    const std::uint32_t version = h.u32();
    const std::uint32_t feature_definition = h.u32();
    const std::uint32_t feature_count = h.u32();
    LegForestData d;
    d.tree_count = h.u32();
    d.depth = h.u32();
    const std::uint64_t length = h.u64();
    const std::uint32_t payload_crc = h.u32();
    const std::uint32_t header_crc = h.u32();
    if (detail::crc32(bytes.data(), kLegModelHeaderBytes - 4) != header_crc) fail("header checksum mismatch (corrupted)");
    if (version != kLegModelFormatVersion) {
      fail("format version " + std::to_string(version) + ", this build reads " + std::to_string(kLegModelFormatVersion));
    }
    if (feature_definition != kLegFeatureDefinitionId || feature_count != kLegFeatureCount) {
      fail("made for another leg feature definition (id " + std::to_string(feature_definition) + ", " +
           std::to_string(feature_count) + " features; this build " + std::to_string(kLegFeatureDefinitionId) + ", " +
           std::to_string(kLegFeatureCount) + ")");
    }
    if (d.tree_count < 1 || d.tree_count > kMaxLegTrees) fail("tree count " + std::to_string(d.tree_count));
    if (d.depth < 1 || d.depth > kMaxLegTreeDepth) fail("tree depth " + std::to_string(d.depth));
    const std::size_t body_size = bytes.size() - kLegModelHeaderBytes;
    if (length != body_size) {
      fail("payload length " + std::to_string(length) + " but the file holds " + std::to_string(body_size) +
           " bytes after the header (truncated or padded)");
    }
    if (body_size != payload_bytes(d.tree_count, d.depth)) {
      fail("payload of " + std::to_string(body_size) + " bytes does not hold " + std::to_string(d.tree_count) +
           " trees of depth " + std::to_string(d.depth));
    }
    const std::uint8_t* body = bytes.data() + kLegModelHeaderBytes;
    if (detail::crc32(body, body_size) != payload_crc) fail("payload checksum mismatch (corrupted)");
    detail::ByteReader r(body, body_size);
    d.seed = r.u64();
    d.positives = r.u64();
    d.negatives = r.u64();
    d.min_samples_split = r.u32();
    d.features_per_split = r.u32();
    const std::size_t nodes = nodes_per_tree(d.depth);
    const std::size_t leaves = leaves_per_tree(d.depth);
    d.feature.resize(d.tree_count * nodes);
    d.threshold.resize(d.tree_count * nodes);
    d.vote.resize(d.tree_count * leaves);
    for (std::uint32_t t = 0; t < d.tree_count; ++t) {
      r.raw(d.feature.data() + t * nodes, nodes);
      for (std::size_t i = 0; i < nodes; ++i) d.threshold[t * nodes + i] = r.f32();
      r.raw(d.vote.data() + t * leaves, leaves);
    }
    return LegForest(std::move(d));
  } catch (const detail::FormatError& e) {
    fail(e.what());
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  throw LegModelFormatError("leg model file refused");  // not reached
}

}  // namespace motl
