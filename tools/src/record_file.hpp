#pragma once
// MOTL's record files (laser_scans.bin, depth_frames.bin; tools/sim/FORMATS.md): a 12-byte header
// (magic, version), then records of u32 size, `size` bytes, u32 CRC-32 of those bytes. Reading
// checks the size bound and the CRC; what a record means is its codec's (core/). Streaming; owned
// by one thread.

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace motl::tools {

class RecordFileReader {
 public:
  // `check_header` throws (any std::exception) when the 12 bytes are not this kind of file.
  // Throws std::runtime_error naming the file when it cannot be opened or its header is refused.
  RecordFileReader(const std::string& path, std::uint32_t max_record_bytes,
                   const std::function<void(const std::uint8_t*, std::size_t)>& check_header,
                   std::uint32_t (*crc)(const std::uint8_t*, std::size_t));
  // The next record's bytes; false at the end (between records). Throws std::runtime_error naming
  // the file, the record and its byte offset when a record is truncated, too large or corrupt.
  bool next(std::vector<std::uint8_t>& record);
  // Throws std::runtime_error naming the file and the last record read, with `what`: for a
  // record its codec refused.
  [[noreturn]] void fail(const std::string& what) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream file_;
  std::uint32_t max_bytes_;
  std::uint32_t (*crc_)(const std::uint8_t*, std::size_t);
  std::uint64_t records_ = 0;
  std::streamoff offset_ = 0;
};

}  // namespace motl::tools
