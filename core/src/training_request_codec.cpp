#include "motl/core/training_request_codec.hpp"

#include <cmath>
#include <string>

#include "binary_codec.hpp"
#include "motl/core/feature_scaling.hpp"

namespace motl {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'T', 'L', 'J', 'O', 'B', '\0'};
constexpr std::size_t kOptionBytes = 4 * 8 + 1 + 4 + 1 + 4 + 6 * 8 + 8;
constexpr std::size_t kSampleBytes = kFeatureCount * 4 + 1;

double finite(detail::ByteReader& r, const char* name) {
  const double v = r.f64();
  if (!std::isfinite(v)) throw TrainingRequestFormatError(std::string("training request refused: non-finite ") + name);
  return v;
}

}  // namespace

std::vector<std::uint8_t> serialize_training_request(const std::vector<Sample>& samples, const SvmOptions& svm,
                                                     std::uint32_t iteration) {
  detail::ByteWriter w;
  w.f64(svm.c);
  w.f64(svm.gamma);
  w.f64(svm.cache_size_mb);
  w.f64(svm.eps);
  w.u8(svm.shrinking ? 1 : 0);
  w.u32(svm.random_seed);
  const GridSearchOptions& g = svm.grid;
  w.u8(g.enabled ? 1 : 0);
  w.i32(g.folds);
  w.f64(g.log2_c_min);
  w.f64(g.log2_c_max);
  w.f64(g.log2_c_step);
  w.f64(g.log2_gamma_min);
  w.f64(g.log2_gamma_max);
  w.f64(g.log2_gamma_step);
  w.u64(samples.size());
  for (const Sample& s : samples) {
    for (float v : s.features) w.f32(v);
    w.u8(static_cast<std::uint8_t>(s.label));
  }
  return detail::wrap(kMagic, kTrainingRequestFormatVersion, kFeatureDefinitionId, iteration, w.bytes());
}

TrainingRequest deserialize_training_request(const std::vector<std::uint8_t>& bytes) {
  try {
    const detail::Envelope e = detail::unwrap(bytes, kMagic, kTrainingRequestFormatVersion, "training request");
    detail::ByteReader r(e.payload, e.payload_size);
    TrainingRequest q;
    q.iteration = e.iteration;
    SvmOptions& svm = q.svm;
    svm.c = finite(r, "C");
    svm.gamma = finite(r, "gamma");
    svm.cache_size_mb = finite(r, "cache size");
    svm.eps = finite(r, "eps");
    const std::uint8_t shrinking = r.u8();
    svm.random_seed = r.u32();
    const std::uint8_t grid = r.u8();
    if (shrinking > 1 || grid > 1) throw TrainingRequestFormatError("training request refused: bad flag");
    svm.shrinking = shrinking == 1;
    GridSearchOptions& g = svm.grid;
    g.enabled = grid == 1;
    g.folds = r.i32();
    g.log2_c_min = finite(r, "grid bound");
    g.log2_c_max = finite(r, "grid bound");
    g.log2_c_step = finite(r, "grid step");
    g.log2_gamma_min = finite(r, "grid bound");
    g.log2_gamma_max = finite(r, "grid bound");
    g.log2_gamma_step = finite(r, "grid step");
    if (svm.c <= 0.0 || svm.gamma <= 0.0 || svm.cache_size_mb <= 0.0 || svm.eps <= 0.0) {
      throw TrainingRequestFormatError("training request refused: C, gamma, cache size and eps must be positive");
    }
    const std::uint64_t count = r.u64();
    // Compare the count with the length before allocating: an absurd count is refused, not tried.
    if (count > e.payload_size || kOptionBytes + count * kSampleBytes != e.payload_size) {
      throw TrainingRequestFormatError("training request refused: sample count does not match the payload length");
    }
    q.samples.resize(count);
    for (Sample& s : q.samples) {
      for (float& v : s.features) v = r.f32();
      s.label = static_cast<std::int8_t>(r.u8());
      if ((s.label != 1 && s.label != -1) || !all_finite(s.features)) {
        throw TrainingRequestFormatError("training request refused: invalid sample at byte " +
                                         std::to_string(detail::kEnvelopeBytes + r.offset()));
      }
    }
    return q;
  } catch (const detail::FormatError& e) {
    throw TrainingRequestFormatError(e.what());
  }
}

}  // namespace motl
