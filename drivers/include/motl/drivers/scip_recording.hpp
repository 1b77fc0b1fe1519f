#pragma once
// A recorded SCIP byte stream (`hokuyo.scip` in a recording directory, tools/sim/FORMATS.md):
// the bytes a host read from a Hokuyo, chunk by chunk, each with the host time it was read.
// Replaying it means handing every chunk to hokuyo::Stream::add(bytes, host_ns), exactly as the
// live client does. All fields little-endian:
//
//   header, 16 bytes:
//     0  char[8]  magic "MOTLSCIP"
//     8  u32      version (1)
//    12  u32      header size in bytes (16; a reader skips what it does not know)
//   then records until the end of the file:
//     i64  host_ns   host receive time, CLOCK_REALTIME ns; never decreases
//     u32  length    1..kMaxScipChunkBytes
//     u8[length]     the bytes as read (any chunking; a reply may span records)
//
// The writer and the reader are owned by one thread each (thread-compatible).

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "motl/core/time.hpp"

namespace motl {

inline constexpr char kScipRecordingMagic[8] = {'M', 'O', 'T', 'L', 'S', 'C', 'I', 'P'};
inline constexpr std::uint32_t kScipRecordingVersion = 1;
inline constexpr std::uint32_t kScipRecordingHeaderBytes = 16;
inline constexpr std::uint32_t kScipRecordHeaderBytes = 12;
// A UTM-30LX ME reply is ~6.7 kB; anything near this size is a corrupt length field.
inline constexpr std::uint32_t kMaxScipChunkBytes = 1u << 20;

// Throws std::runtime_error naming the file on I/O failure, std::invalid_argument for a chunk
// that is empty, too large or earlier than the previous one.
class ScipRecordingWriter {
 public:
  explicit ScipRecordingWriter(const std::string& path);
  ~ScipRecordingWriter();
  ScipRecordingWriter(const ScipRecordingWriter&) = delete;
  ScipRecordingWriter& operator=(const ScipRecordingWriter&) = delete;

  void write(TimeNs host_ns, std::string_view bytes);
  void close();  // flushes and closes; also done by the destructor (which cannot report errors)

  std::uint64_t records() const { return records_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t records_ = 0;
  std::uint64_t bytes_ = 0;
  TimeNs last_host_ns_ = 0;
};

// The constructor throws std::runtime_error naming the file when it cannot be opened or its
// header is not a version 1 SCIP recording. next() never throws for bad content.
class ScipRecordingReader {
 public:
  explicit ScipRecordingReader(const std::string& path);
  ~ScipRecordingReader();
  ScipRecordingReader(const ScipRecordingReader&) = delete;
  ScipRecordingReader& operator=(const ScipRecordingReader&) = delete;

  // The next chunk. False at the end of the file, and (for good) at the first truncated or
  // corrupt record, after which error() says what and where ("hokuyo.scip: record 12 at byte
  // 80012: truncated: 3 of 6702 bytes"); error() stays empty at a clean end.
  bool next(TimeNs& host_ns, std::string& bytes);

  const std::string& error() const { return error_; }
  std::uint64_t records() const { return records_; }  // chunks returned so far

 private:
  bool fail(const std::string& what);

  std::FILE* file_ = nullptr;
  std::string path_;
  std::string error_;
  std::uint64_t records_ = 0;
  std::uint64_t offset_ = 0;  // of the next record
  TimeNs last_host_ns_ = 0;
  bool done_ = false;
};

}  // namespace motl
