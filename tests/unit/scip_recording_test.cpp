// hokuyo.scip files: round trip, and truncated or corrupt files end with a clear error, never a
// crash or a wrong chunk.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "motl/drivers/scip_recording.hpp"

namespace motl {
namespace {

std::string temp_path(const char* name) { return ::testing::TempDir() + "/" + name; }

std::vector<std::pair<TimeNs, std::string>> sample_chunks() {
  std::vector<std::pair<TimeNs, std::string>> chunks;
  chunks.emplace_back(1767268800000000000, "VV\n00P\nVEND:Hokuyo;[\n\n");
  chunks.emplace_back(1767268800001000000, std::string(6702, '0'));
  chunks.emplace_back(1767268800001000000, std::string("\0\n\xff", 3));  // any bytes, same time
  chunks.emplace_back(1767268800026000000, "ME0000108001000\n99b\n");
  return chunks;
}

void write_sample(const std::string& path) {
  ScipRecordingWriter w(path);
  for (const auto& [t, bytes] : sample_chunks()) w.write(t, bytes);
  EXPECT_EQ(w.records(), 4u);
  w.close();
}

std::vector<std::pair<TimeNs, std::string>> read_all(ScipRecordingReader& r) {
  std::vector<std::pair<TimeNs, std::string>> out;
  TimeNs t = 0;
  std::string bytes;
  while (r.next(t, bytes)) out.emplace_back(t, bytes);
  return out;
}

TEST(ScipRecordingTest, RoundTrip) {
  const std::string path = temp_path("round_trip.scip");
  write_sample(path);
  EXPECT_EQ(std::filesystem::file_size(path), 16u + 4 * 12u + 22 + 6702 + 3 + 20);
  ScipRecordingReader r(path);
  EXPECT_EQ(read_all(r), sample_chunks());
  EXPECT_TRUE(r.error().empty()) << r.error();
  EXPECT_EQ(r.records(), 4u);
  TimeNs t = 0;
  std::string bytes;
  EXPECT_FALSE(r.next(t, bytes));  // stays at the end
}

TEST(ScipRecordingTest, EmptyRecordingEndsCleanly) {
  const std::string path = temp_path("empty.scip");
  ScipRecordingWriter(path).close();
  ScipRecordingReader r(path);
  EXPECT_TRUE(read_all(r).empty());
  EXPECT_TRUE(r.error().empty());
}

TEST(ScipRecordingTest, TruncatedFileIsAClearError) {
  const std::string path = temp_path("truncated.scip");
  write_sample(path);
  const auto full = std::filesystem::file_size(path);
  // Inside the last record's bytes, and inside its header.
  for (const std::uintmax_t cut : {std::uintmax_t{5}, std::uintmax_t{20 + 12 - 4}}) {
    write_sample(path);
    std::filesystem::resize_file(path, full - cut);
    ScipRecordingReader r(path);
    const auto chunks = read_all(r);
    ASSERT_EQ(chunks.size(), 3u) << "cut " << cut;
    EXPECT_NE(r.error().find("record 3"), std::string::npos) << r.error();
    EXPECT_NE(r.error().find("truncated"), std::string::npos) << r.error();
  }
}

TEST(ScipRecordingTest, CorruptFilesAreRefusedWithTheReason) {
  const std::string path = temp_path("corrupt.scip");
  auto patch = [&](long offset, const std::string& bytes) {
    write_sample(path);
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    ASSERT_NE(f, nullptr);
    std::fseek(f, offset, SEEK_SET);
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  };
  // A length field far beyond any chunk (record 1's length at 16 + 12 + 22 + 8).
  patch(58, std::string("\xff\xff\xff\x7f", 4));
  {
    ScipRecordingReader r(path);
    EXPECT_EQ(read_all(r).size(), 1u);
    EXPECT_NE(r.error().find("corrupt length"), std::string::npos) << r.error();
  }
  // Host time going back (record 1's stamp set to 0).
  patch(50, std::string(8, '\0'));
  {
    ScipRecordingReader r(path);
    EXPECT_EQ(read_all(r).size(), 1u);
    EXPECT_NE(r.error().find("host time"), std::string::npos) << r.error();
  }
  // Not a recording, another version, a missing file.
  patch(0, "PCAPFILE");
  EXPECT_THROW(ScipRecordingReader{path}, std::runtime_error);
  patch(8, std::string("\x02\0\0\0", 4));
  try {
    ScipRecordingReader r(path);
    FAIL() << "version 2 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << "MOTL";
  EXPECT_THROW(ScipRecordingReader{path}, std::runtime_error);
  EXPECT_THROW(ScipRecordingReader{temp_path("does_not_exist.scip")}, std::runtime_error);
}

TEST(ScipRecordingTest, WriterRefusesEmptyChunksAndTimeGoingBack) {
  ScipRecordingWriter w(temp_path("refused.scip"));
  EXPECT_THROW(w.write(10, ""), std::invalid_argument);
  w.write(10, "a");
  EXPECT_THROW(w.write(9, "b"), std::invalid_argument);
  w.write(10, "c");
  EXPECT_EQ(w.records(), 2u);
  EXPECT_EQ(w.bytes(), 2u);
}

}  // namespace
}  // namespace motl
