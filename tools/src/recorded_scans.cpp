#include "recorded_scans.hpp"

#include <filesystem>
#include <stdexcept>

#include "motl/core/laser_scan_codec.hpp"

namespace motl::tools {

namespace {
std::string scip_path(const std::string& dir) { return (std::filesystem::path(dir) / "hokuyo.scip").string(); }
std::string file_path(const std::string& dir) { return (std::filesystem::path(dir) / "laser_scans.bin").string(); }
bool is_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
}  // namespace

bool RecordedScans::exists(const std::string& recording_dir) {
  return is_file(scip_path(recording_dir)) || is_file(file_path(recording_dir));
}

RecordedScans::RecordedScans(const std::string& recording_dir) {
  if (is_file(scip_path(recording_dir)) || !is_file(file_path(recording_dir))) {
    path_ = scip_path(recording_dir);
    reader_ = std::make_unique<ScipRecordingReader>(path_);
    return;
  }
  path_ = file_path(recording_dir);
  file_.open(path_, std::ios::binary);
  if (!file_) throw std::runtime_error(path_ + ": cannot open");
  std::uint8_t header[12];
  file_.read(reinterpret_cast<char*>(header), sizeof header);
  try {
    check_laser_scan_file_header(header, static_cast<std::size_t>(file_.gcount()));
  } catch (const LaserScanFormatError& e) {
    throw std::runtime_error(path_ + ": " + e.what());
  }
}

bool RecordedScans::fill() { return reader_ ? fill_scip() : fill_file(); }

bool RecordedScans::fill_scip() {
  TimeNs host_ns = 0;
  while (ready_.empty()) {
    if (!reader_->next(host_ns, chunk_)) {
      if (!reader_->error().empty()) throw std::runtime_error(reader_->error());
      return false;
    }
    decoded_.clear();
    stream_.add(chunk_, host_ns, decoded_);
    for (LaserScan& s : decoded_) ready_.push_back(std::move(s));
  }
  return true;
}

bool RecordedScans::fill_file() {
  if (!ready_.empty()) return true;
  const std::streamoff offset = file_.tellg();
  std::uint32_t size = 0;
  file_.read(reinterpret_cast<char*>(&size), sizeof size);
  if (file_.gcount() == 0) return false;  // the end, between records
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(path_ + ": record " + std::to_string(records_) + " at byte " + std::to_string(offset) +
                             ": " + what);
  };
  if (file_.gcount() != sizeof size) fail("truncated size field");
  if (size > kMaxLaserScanRecordBytes) fail("a record of " + std::to_string(size) + " bytes");
  record_.resize(size);
  std::uint32_t crc = 0;
  file_.read(reinterpret_cast<char*>(record_.data()), size);
  if (static_cast<std::uint32_t>(file_.gcount()) != size) fail("truncated");
  file_.read(reinterpret_cast<char*>(&crc), sizeof crc);
  if (file_.gcount() != sizeof crc) fail("truncated CRC");
  if (crc != laser_scan_record_crc(record_.data(), record_.size())) fail("CRC mismatch (corrupt)");
  try {
    ready_.push_back(decode_laser_scan(record_.data(), record_.size()));
  } catch (const LaserScanFormatError& e) {
    fail(e.what());
  }
  ++records_;
  return true;
}

bool RecordedScans::next(LaserScan& out) {
  if (!fill()) return false;
  out = std::move(ready_.front());
  ready_.pop_front();
  return true;
}

bool RecordedScans::peek_stamp(TimeNs& stamp_ns) {
  if (!fill()) return false;
  stamp_ns = ready_.front().stamp_ns();
  return true;
}

}  // namespace motl::tools
