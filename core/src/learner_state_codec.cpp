#include "motl/core/learner_state_codec.hpp"

#include <cmath>
#include <string>

#include "binary_codec.hpp"

namespace motl {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'T', 'L', 'S', 'M', 'P', '\0'};
constexpr std::size_t kSampleBytes = kFeatureCount * 4 + 1 + 8 + 8;
constexpr std::size_t kFixedBytes = 1 + 5 * 8 + 4 * 8;

void write_sample(detail::ByteWriter& w, const Sample& s) {
  for (float v : s.features) w.f32(v);
  w.u8(static_cast<std::uint8_t>(s.label));
  w.i64(s.stamp_ns);
  w.u64(s.source_id);
}

Sample read_sample(detail::ByteReader& r) {
  Sample s;
  for (float& v : s.features) v = r.f32();
  s.label = static_cast<std::int8_t>(r.u8());
  s.stamp_ns = r.i64();
  s.source_id = r.u64();
  if ((s.label != 1 && s.label != -1) || !all_finite(s.features)) {
    throw SampleStoreFormatError("sample store refused: invalid sample at byte " + std::to_string(r.offset()));
  }
  return s;
}

}  // namespace

std::vector<std::uint8_t> serialize_learner_state(const LearnerState& s) {
  detail::ByteWriter w;
  w.u8(s.halted ? 1 : 0);
  w.u64(s.positives_seen);
  w.u64(s.negatives_seen);
  w.u64(s.batch_positives);
  w.u64(s.batch_negatives);
  w.u64(s.rng_state);
  w.u64(s.positives.size());
  w.u64(s.negatives.size());
  w.u64(s.validation.size());
  w.u64(s.stability.size());
  for (const Sample& x : s.positives) write_sample(w, x);
  for (const Sample& x : s.negatives) write_sample(w, x);
  for (const Sample& x : s.validation) write_sample(w, x);
  for (double v : s.stability) w.f64(v);
  return detail::wrap(kMagic, kSampleStoreFormatVersion, kFeatureDefinitionId, s.iteration, w.bytes());
}

LearnerState deserialize_learner_state(const std::vector<std::uint8_t>& bytes) {
  try {
    const detail::Envelope e = detail::unwrap(bytes, kMagic, kSampleStoreFormatVersion, "sample store");
    detail::ByteReader r(e.payload, e.payload_size);
    LearnerState s;
    s.iteration = e.iteration;
    const std::uint8_t halted = r.u8();
    if (halted > 1) throw SampleStoreFormatError("sample store refused: bad halted flag");
    s.halted = halted == 1;
    s.positives_seen = r.u64();
    s.negatives_seen = r.u64();
    s.batch_positives = r.u64();
    s.batch_negatives = r.u64();
    s.rng_state = r.u64();
    const std::uint64_t n_pos = r.u64();
    const std::uint64_t n_neg = r.u64();
    const std::uint64_t n_val = r.u64();
    const std::uint64_t n_stab = r.u64();
    // Compare counts with the length before allocating: an absurd count is refused, not tried.
    const std::uint64_t limit = e.payload_size;
    if (n_pos > limit || n_neg > limit || n_val > limit || n_stab > limit ||
        kFixedBytes + (n_pos + n_neg + n_val) * kSampleBytes + n_stab * 8 != e.payload_size) {
      throw SampleStoreFormatError("sample store refused: counts do not match the payload length");
    }
    if (n_pos > s.positives_seen || n_neg > s.negatives_seen || n_stab != s.iteration) {
      throw SampleStoreFormatError("sample store refused: inconsistent counters");
    }
    for (std::uint64_t i = 0; i < n_pos; ++i) s.positives.push_back(read_sample(r));
    for (std::uint64_t i = 0; i < n_neg; ++i) s.negatives.push_back(read_sample(r));
    for (std::uint64_t i = 0; i < n_val; ++i) s.validation.push_back(read_sample(r));
    for (std::uint64_t i = 0; i < n_stab; ++i) {
      s.stability.push_back(r.f64());
      if (!std::isfinite(s.stability.back())) throw SampleStoreFormatError("sample store refused: non-finite stability");
    }
    for (const Sample& x : s.positives) {
      if (x.label != 1) throw SampleStoreFormatError("sample store refused: negative sample among positives");
    }
    for (const Sample& x : s.negatives) {
      if (x.label != -1) throw SampleStoreFormatError("sample store refused: positive sample among negatives");
    }
    return s;
  } catch (const detail::FormatError& e) {
    throw SampleStoreFormatError(e.what());
  }
}

}  // namespace motl
