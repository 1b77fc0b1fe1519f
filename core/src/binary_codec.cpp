#include "binary_codec.hpp"

#include <array>
#include <cstring>
#include <string>

#include "motl/core/detection.hpp"

namespace motl::detail {
namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::vector<std::uint8_t> wrap(const char (&magic)[8], std::uint32_t version, std::uint32_t feature_definition_id,
                               std::uint32_t iteration, const std::vector<std::uint8_t>& payload) {
  ByteWriter out;
  out.raw(magic, 8);
  out.u32(version);
  out.u32(feature_definition_id);
  out.u32(static_cast<std::uint32_t>(kFeatureCount));
  out.u32(iteration);
  out.u64(payload.size());
  out.u32(crc32(payload.data(), payload.size()));
  out.u32(crc32(out.bytes().data(), out.bytes().size()));
  out.raw(payload.data(), payload.size());
  return std::move(out.bytes());
}

Envelope unwrap(const std::vector<std::uint8_t>& bytes, const char (&magic)[8], std::uint32_t version,
                const char* what) {
  const std::string kind(what);
  auto fail = [&kind](const std::string& why) { throw FormatError(kind + " refused: " + why); };
  if (bytes.size() < kEnvelopeBytes) {
    fail("truncated: " + std::to_string(bytes.size()) + " bytes, the header alone is " + std::to_string(kEnvelopeBytes));
  }
  if (std::memcmp(bytes.data(), magic, 8) != 0) fail("wrong magic (not a " + kind + ")");
  ByteReader h(bytes.data() + 8, kEnvelopeBytes - 8);
  Envelope e;
  e.version = h.u32();
  e.feature_definition_id = h.u32();
  const std::uint32_t feature_count = h.u32();
  e.iteration = h.u32();
  const std::uint64_t length = h.u64();
  const std::uint32_t payload_crc = h.u32();
  const std::uint32_t header_crc = h.u32();
  if (crc32(bytes.data(), kEnvelopeBytes - 4) != header_crc) fail("header checksum mismatch (corrupted)");
  if (e.version != version) {
    fail("format version " + std::to_string(e.version) + ", this build reads " + std::to_string(version));
  }
  if (e.feature_definition_id != kFeatureDefinitionId) {
    fail("made for another feature definition (id " + std::to_string(e.feature_definition_id) + ", this build " +
         std::to_string(kFeatureDefinitionId) + ")");
  }
  if (feature_count != kFeatureCount) fail("feature count " + std::to_string(feature_count));
  if (length != bytes.size() - kEnvelopeBytes) {
    fail("payload length " + std::to_string(length) + " but the file holds " +
         std::to_string(bytes.size() - kEnvelopeBytes) + " bytes after the header (truncated or padded)");
  }
  e.payload = bytes.data() + kEnvelopeBytes;
  e.payload_size = static_cast<std::size_t>(length);
  if (crc32(e.payload, e.payload_size) != payload_crc) fail("payload checksum mismatch (corrupted)");
  return e;
}

std::vector<std::uint8_t> record_file_header(const char (&magic)[8], std::uint32_t version) {
  ByteWriter w;
  w.raw(magic, 8);
  w.u32(version);
  return w.bytes();
}

void check_record_file_header(const std::uint8_t* data, std::size_t size, const char (&magic)[8],
                              std::uint32_t version, const char* kind) {
  if (size < 12 || std::memcmp(data, magic, 8) != 0)
    throw FormatError(std::string("not a ") + kind + " file (no " + std::string(magic, 8) + " magic)");
  std::uint32_t found = 0;
  std::memcpy(&found, data + 8, sizeof found);
  if (found != version)
    throw FormatError(std::string(kind) + " file version " + std::to_string(found) + ", this build reads " +
                      std::to_string(version));
}

void append_record(const std::vector<std::uint8_t>& body, std::vector<std::uint8_t>& out) {
  ByteWriter record;
  record.u32(static_cast<std::uint32_t>(body.size()));
  record.raw(body.data(), body.size());
  record.u32(crc32(body.data(), body.size()));
  out.insert(out.end(), record.bytes().begin(), record.bytes().end());
}

}  // namespace motl::detail
