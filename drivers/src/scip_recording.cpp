#include "motl/drivers/scip_recording.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>

#include "byte_io.hpp"

namespace motl {
namespace {

void write_le64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint64_t read_le64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace

ScipRecordingWriter::ScipRecordingWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create SCIP recording");
  std::uint8_t header[kScipRecordingHeaderBytes];
  std::memcpy(header, kScipRecordingMagic, sizeof kScipRecordingMagic);
  detail::write_le32(header + 8, kScipRecordingVersion);
  detail::write_le32(header + 12, kScipRecordingHeaderBytes);
  if (std::fwrite(header, 1, sizeof header, file_) != sizeof header) {
    throw std::runtime_error(path_ + ": write failed");
  }
}

ScipRecordingWriter::~ScipRecordingWriter() {
  try {
    close();
  } catch (...) {  // destructors do not throw; close() explicitly to see errors
  }
}

void ScipRecordingWriter::write(TimeNs host_ns, std::string_view bytes) {
  if (file_ == nullptr) throw std::runtime_error(path_ + ": write after close");
  if (bytes.empty() || bytes.size() > kMaxScipChunkBytes) {
    throw std::invalid_argument(path_ + ": a chunk must hold 1.." + std::to_string(kMaxScipChunkBytes) +
                                " bytes, not " + std::to_string(bytes.size()));
  }
  if (records_ > 0 && host_ns < last_host_ns_) {
    throw std::invalid_argument(path_ + ": host time goes back (" + std::to_string(host_ns) + " after " +
                                std::to_string(last_host_ns_) + ")");
  }
  std::uint8_t header[kScipRecordHeaderBytes];
  write_le64(header, static_cast<std::uint64_t>(host_ns));
  detail::write_le32(header + 8, static_cast<std::uint32_t>(bytes.size()));
  if (std::fwrite(header, 1, sizeof header, file_) != sizeof header ||
      std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error(path_ + ": write failed");
  }
  last_host_ns_ = host_ns;
  ++records_;
  bytes_ += bytes.size();
}

void ScipRecordingWriter::close() {
  if (file_ == nullptr) return;
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw std::runtime_error(path_ + ": write failed");
}

ScipRecordingReader::ScipRecordingReader(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot open SCIP recording");
  std::uint8_t header[kScipRecordingHeaderBytes];
  const std::size_t n = std::fread(header, 1, sizeof header, file_);
  std::string why;
  if (n < sizeof header || std::memcmp(header, kScipRecordingMagic, sizeof kScipRecordingMagic) != 0) {
    why = "not a SCIP recording (no MOTLSCIP header)";
  } else if (detail::read_le32(header + 8) != kScipRecordingVersion) {
    why = "SCIP recording version " + std::to_string(detail::read_le32(header + 8)) + " is not supported (only 1)";
  } else if (detail::read_le32(header + 12) < kScipRecordingHeaderBytes) {
    why = "corrupt header (header size " + std::to_string(detail::read_le32(header + 12)) + ")";
  } else {
    offset_ = detail::read_le32(header + 12);
    if (offset_ > sizeof header &&
        std::fseek(file_, static_cast<long>(offset_), SEEK_SET) != 0) {
      why = "cannot seek past the header";
    }
  }
  if (!why.empty()) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path_ + ": " + why);
  }
}

ScipRecordingReader::~ScipRecordingReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool ScipRecordingReader::fail(const std::string& what) {
  error_ = path_ + ": record " + std::to_string(records_) + " at byte " + std::to_string(offset_) + ": " + what;
  done_ = true;
  return false;
}

bool ScipRecordingReader::next(TimeNs& host_ns, std::string& bytes) {
  if (done_ || file_ == nullptr) return false;
  std::uint8_t header[kScipRecordHeaderBytes];
  const std::size_t n = std::fread(header, 1, sizeof header, file_);
  if (n == 0 && std::feof(file_)) {
    done_ = true;  // a clean end: exactly after the last record
    return false;
  }
  if (n < sizeof header) {
    return fail(std::ferror(file_) ? "read error" : "truncated record header (" + std::to_string(n) + " of 12 bytes)");
  }
  const auto stamp = static_cast<TimeNs>(read_le64(header));
  const std::uint32_t length = detail::read_le32(header + 8);
  if (length == 0 || length > kMaxScipChunkBytes) {
    return fail("corrupt length " + std::to_string(length) + " (1.." + std::to_string(kMaxScipChunkBytes) + ")");
  }
  if (records_ > 0 && stamp < last_host_ns_) {
    return fail("corrupt host time " + std::to_string(stamp) + " before the previous " +
                std::to_string(last_host_ns_));
  }
  bytes.resize(length);
  const std::size_t got = std::fread(bytes.data(), 1, length, file_);
  if (got < length) {
    bytes.clear();
    return fail(std::ferror(file_) ? "read error"
                                   : "truncated: " + std::to_string(got) + " of " + std::to_string(length) + " bytes");
  }
  host_ns = stamp;
  last_host_ns_ = stamp;
  offset_ += kScipRecordHeaderBytes + length;
  ++records_;
  return true;
}

}  // namespace motl
