// Leg classifier files through deserialize_leg_forest (core leg_classifier.hpp), as motld loads
// legs.model: as given, and with both CRC-32s recomputed so that mutations reach the tree
// checks. An accepted file must serialize back to the same bytes and give probabilities in
// [0, 1] for any finite features.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "binary_codec.hpp"
#include "motl/core/leg_classifier.hpp"

namespace {

constexpr std::size_t kHeaderBytes = 44;  // leg_classifier.hpp "Model file"
constexpr std::size_t kPayloadCrcAt = 36;
constexpr std::size_t kHeaderCrcAt = 40;

std::vector<std::uint8_t> resealed(std::vector<std::uint8_t> bytes) {
  if (bytes.size() < kHeaderBytes) return bytes;
  const std::uint32_t payload = motl::detail::crc32(bytes.data() + kHeaderBytes, bytes.size() - kHeaderBytes);
  std::memcpy(bytes.data() + kPayloadCrcAt, &payload, 4);
  const std::uint32_t header = motl::detail::crc32(bytes.data(), kHeaderCrcAt);
  std::memcpy(bytes.data() + kHeaderCrcAt, &header, 4);
  return bytes;
}

void try_forest(const std::vector<std::uint8_t>& bytes) {
  try {
    const motl::LegForest forest = motl::deserialize_leg_forest(bytes);
    if (motl::serialize(forest) != bytes) std::abort();
    motl::LegFeatureVector x{};
    for (int k = 0; k < 3; ++k) {
      const double p = forest.probability(x);
      if (!(p >= 0.0 && p <= 1.0)) std::abort();
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(i * static_cast<std::size_t>(k + 1)) - 5.0f;
    }
  } catch (const motl::LegModelFormatError&) {
    // refused with a message, as documented
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  try_forest(bytes);
  try_forest(resealed(bytes));
  return 0;
}
