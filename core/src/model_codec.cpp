#include "motl/core/model_codec.hpp"

#include <string>

#include "binary_codec.hpp"

namespace motl {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'T', 'L', 'S', 'V', 'M', '\0'};

// Payload bytes for l support vectors.
constexpr std::size_t payload_bytes(std::size_t l) {
  return 8 + 8 + 8 + 8 + 2 * 4 * kFeatureCount + 2 * 4 + 2 * 4 + 3 * 8 + l * 8 + l * kFeatureCount * 8;
}

}  // namespace

std::vector<std::uint8_t> serialize(const Model& model) {
  const ModelData& d = model.data();
  detail::ByteWriter w;
  w.u64(d.positives);
  w.u64(d.negatives);
  w.f64(d.c);
  w.f64(d.gamma);
  for (float v : d.scaling.min) w.f32(v);
  for (float v : d.scaling.max) w.f32(v);
  w.i32(d.labels[0]);
  w.i32(d.labels[1]);
  w.i32(d.sv_counts[0]);
  w.i32(d.sv_counts[1]);
  w.f64(d.rho);
  w.f64(d.prob_a);
  w.f64(d.prob_b);
  for (double v : d.sv_coef) w.f64(v);
  for (double v : d.support_vectors) w.f64(v);
  return detail::wrap(kMagic, kModelFormatVersion, d.feature_definition_id, d.iteration, w.bytes());
}

Model deserialize(const std::vector<std::uint8_t>& bytes) {
  try {
    const detail::Envelope e = detail::unwrap(bytes, kMagic, kModelFormatVersion, "model file");
    detail::ByteReader r(e.payload, e.payload_size);
    ModelData d;
    d.iteration = e.iteration;
    d.feature_definition_id = e.feature_definition_id;
    d.positives = r.u64();
    d.negatives = r.u64();
    d.c = r.f64();
    d.gamma = r.f64();
    for (float& v : d.scaling.min) v = r.f32();
    for (float& v : d.scaling.max) v = r.f32();
    d.labels[0] = r.i32();
    d.labels[1] = r.i32();
    d.sv_counts[0] = r.i32();
    d.sv_counts[1] = r.i32();
    if (d.sv_counts[0] < 0 || d.sv_counts[1] < 0 || d.sv_counts[0] > kMaxSupportVectors ||
        d.sv_counts[1] > kMaxSupportVectors) {
      throw ModelFormatError("model file refused: absurd support vector counts " + std::to_string(d.sv_counts[0]) +
                             ", " + std::to_string(d.sv_counts[1]));
    }
    const auto l = static_cast<std::size_t>(d.sv_counts[0]) + static_cast<std::size_t>(d.sv_counts[1]);
    if (e.payload_size != payload_bytes(l)) {
      throw ModelFormatError("model file refused: payload length does not match " + std::to_string(l) +
                             " support vectors");
    }
    d.rho = r.f64();
    d.prob_a = r.f64();
    d.prob_b = r.f64();
    d.sv_coef.resize(l);
    for (double& v : d.sv_coef) v = r.f64();
    d.support_vectors.resize(l * kFeatureCount);
    for (double& v : d.support_vectors) v = r.f64();
    return Model(std::move(d));
  } catch (const detail::FormatError& e) {
    throw ModelFormatError(e.what());
  } catch (const std::invalid_argument& e) {
    throw ModelFormatError(std::string("model file refused: ") + e.what());
  }
}

}  // namespace motl
