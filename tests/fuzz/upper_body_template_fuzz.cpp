// The upper-body template files through decode_upper_body_template, as motld loads
// upper_body.template_file: as given, and with both CRC-32s recomputed so that mutations reach
// the value checks. An accepted file must encode back to the same bytes. (The detector on
// depth frames is fuzz_upper_body.)

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "binary_codec.hpp"
#include "motl/core/upper_body_template.hpp"

namespace {

constexpr std::size_t kPayloadCrcAt = 28;  // upper_body_template.hpp "Template file"
constexpr std::size_t kHeaderCrcAt = 32;

std::vector<std::uint8_t> resealed(std::vector<std::uint8_t> bytes) {
  if (bytes.size() < motl::kUpperBodyTemplateHeaderBytes) return bytes;
  const std::uint32_t payload = motl::detail::crc32(bytes.data() + motl::kUpperBodyTemplateHeaderBytes,
                                                    bytes.size() - motl::kUpperBodyTemplateHeaderBytes);
  std::memcpy(bytes.data() + kPayloadCrcAt, &payload, 4);
  const std::uint32_t header = motl::detail::crc32(bytes.data(), kHeaderCrcAt);
  std::memcpy(bytes.data() + kHeaderCrcAt, &header, 4);
  return bytes;
}

void try_template(const std::vector<std::uint8_t>& bytes) {
  try {
    const motl::UpperBodyTemplate t = motl::decode_upper_body_template(bytes);
    if (motl::encode_upper_body_template(t) != bytes) std::abort();
  } catch (const motl::UpperBodyTemplateFormatError&) {
    // refused with a message, as documented
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  try_template(bytes);
  try_template(resealed(bytes));
  return 0;
}
