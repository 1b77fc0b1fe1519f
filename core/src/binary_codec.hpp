#pragma once
// Little-endian writer/reader and CRC-32 for MOTL's own file formats (model files, the sample
// store). Private to core/. Values are copied with memcpy (STYLE.md rule 5); the reader never
// reads past its end: a short read throws, so truncation is always an error, never garbage.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace motl::detail {

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), as zlib's crc32(). Detects every
// single-byte change and every burst up to 32 bits, which covers the flipped-byte cases.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

class ByteWriter {
 public:
  void u32(std::uint32_t v) { put(&v, sizeof v); }
  void u64(std::uint64_t v) { put(&v, sizeof v); }
  void i32(std::int32_t v) { put(&v, sizeof v); }
  void i64(std::int64_t v) { put(&v, sizeof v); }
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void f32(float v) { put(&v, sizeof v); }
  void f64(double v) { put(&v, sizeof v); }
  void raw(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  // Host order is little-endian on every platform MOTL targets (amd64, arm64); asserted here so
  // a big-endian build fails instead of writing unreadable files.
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "MOTL file formats assume little-endian");
  void put(const void* v, std::size_t size) { raw(v, size); }
  std::vector<std::uint8_t> bytes_;
};

// Thrown for every malformed input; the message says what and where.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint32_t u32() { return get<std::uint32_t>(); }
  std::uint64_t u64() { return get<std::uint64_t>(); }
  std::int32_t i32() { return get<std::int32_t>(); }
  std::int64_t i64() { return get<std::int64_t>(); }
  std::uint8_t u8() { return get<std::uint8_t>(); }
  float f32() { return get<float>(); }
  double f64() { return get<double>(); }
  void raw(void* out, std::size_t size) {
    need(size);
    std::memcpy(out, data_ + offset_, size);
    offset_ += size;
  }
  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return size_ - offset_; }

 private:
  template <typename T>
  T get() {
    T v;
    raw(&v, sizeof v);
    return v;
  }
  void need(std::size_t size) const {
    if (size > size_ - offset_) {
      throw FormatError("truncated at byte " + std::to_string(size_) + " (needed " +
                        std::to_string(offset_ + size) + ")");
    }
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
};

// The envelope shared by MOTL's files: magic, format version, feature definition id, feature
// count, a 32-bit value (the learning iteration), payload length, CRC-32 of the payload and of
// the 36 header bytes. kEnvelopeBytes long, then the payload.
inline constexpr std::size_t kEnvelopeBytes = 40;

struct Envelope {
  std::uint32_t version = 0;
  std::uint32_t feature_definition_id = 0;
  std::uint32_t iteration = 0;
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
};

std::vector<std::uint8_t> wrap(const char (&magic)[8], std::uint32_t version, std::uint32_t feature_definition_id,
                               std::uint32_t iteration, const std::vector<std::uint8_t>& payload);
// Checks size, magic, header checksum, version, feature definition and count, payload length and
// checksum, in that order; throws FormatError naming the first failure (`what` names the file kind).
Envelope unwrap(const std::vector<std::uint8_t>& bytes, const char (&magic)[8], std::uint32_t version,
                const char* what);

// MOTL's record files (laser_scans.bin, depth_frames.bin, revolutions.bin): a 12-byte header of
// magic and version, then records of u32 size, the body, u32 CRC-32 of the body.
std::vector<std::uint8_t> record_file_header(const char (&magic)[8], std::uint32_t version);
// Throws FormatError: "not a KIND file (no MAGIC magic)" or "KIND file version V, this build reads W".
void check_record_file_header(const std::uint8_t* data, std::size_t size, const char (&magic)[8],
                              std::uint32_t version, const char* kind);
// One record of `body` appended to `out`.
void append_record(const std::vector<std::uint8_t>& body, std::vector<std::uint8_t>& out);

}  // namespace motl::detail
