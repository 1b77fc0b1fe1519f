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
  file_ = std::make_unique<RecordFileReader>(path_, kMaxLaserScanRecordBytes, check_laser_scan_file_header,
                                             laser_scan_record_crc);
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
  if (!file_->next(record_)) return false;
  try {
    ready_.push_back(decode_laser_scan(record_.data(), record_.size()));
  } catch (const LaserScanFormatError& e) {
    file_->fail(e.what());
  }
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
