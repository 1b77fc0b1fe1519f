// Training requests (what motld hands motl-train on its stdin) through
// deserialize_training_request (training_request_codec.hpp), as given and with the checksums
// recomputed (codec_envelope.hpp). An accepted request must serialize back to the same bytes.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "codec_envelope.hpp"
#include "motl/core/training_request_codec.hpp"

namespace {

void try_request(const std::vector<std::uint8_t>& bytes) {
  try {
    const motl::TrainingRequest q = motl::deserialize_training_request(bytes);
    if (motl::serialize_training_request(q.samples, q.svm, q.iteration) != bytes) std::abort();
  } catch (const motl::TrainingRequestFormatError&) {
    // refused with a message, as documented
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  try_request(bytes);
  try_request(motl::fuzz::resealed(bytes));
  return 0;
}
