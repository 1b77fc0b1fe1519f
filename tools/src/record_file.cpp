#include "record_file.hpp"

#include <stdexcept>

namespace motl::tools {

RecordFileReader::RecordFileReader(const std::string& path, std::uint32_t max_record_bytes,
                                   const std::function<void(const std::uint8_t*, std::size_t)>& check_header,
                                   std::uint32_t (*crc)(const std::uint8_t*, std::size_t))
    : path_(path), file_(path, std::ios::binary), max_bytes_(max_record_bytes), crc_(crc) {
  if (!file_) throw std::runtime_error(path_ + ": cannot open");
  std::uint8_t header[12];
  file_.read(reinterpret_cast<char*>(header), sizeof header);
  try {
    check_header(header, static_cast<std::size_t>(file_.gcount()));
  } catch (const std::exception& e) {
    throw std::runtime_error(path_ + ": " + e.what());
  }
}

void RecordFileReader::fail(const std::string& what) const {
  throw std::runtime_error(path_ + ": record " + std::to_string(records_ == 0 ? 0 : records_ - 1) + " at byte " +
                           std::to_string(offset_) + ": " + what);
}

bool RecordFileReader::next(std::vector<std::uint8_t>& record) {
  offset_ = file_.tellg();
  ++records_;
  std::uint32_t size = 0;
  file_.read(reinterpret_cast<char*>(&size), sizeof size);
  if (file_.gcount() == 0) {
    --records_;
    return false;  // the end, between records
  }
  if (file_.gcount() != sizeof size) fail("truncated size field");
  if (size > max_bytes_) fail("a record of " + std::to_string(size) + " bytes");
  record.resize(size);
  file_.read(reinterpret_cast<char*>(record.data()), size);
  if (static_cast<std::uint32_t>(file_.gcount()) != size) fail("truncated");
  std::uint32_t crc = 0;
  file_.read(reinterpret_cast<char*>(&crc), sizeof crc);
  if (file_.gcount() != sizeof crc) fail("truncated CRC");
  if (crc != crc_(record.data(), record.size())) fail("CRC mismatch (corrupt)");
  return true;
}

}  // namespace motl::tools
