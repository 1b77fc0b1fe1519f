#include "recorded_scans.hpp"

#include <filesystem>
#include <stdexcept>

namespace motl::tools {

namespace {
std::string scip_path(const std::string& dir) { return (std::filesystem::path(dir) / "hokuyo.scip").string(); }
}  // namespace

bool RecordedScans::exists(const std::string& recording_dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(scip_path(recording_dir), ec);
}

RecordedScans::RecordedScans(const std::string& recording_dir)
    : path_(scip_path(recording_dir)), reader_(path_) {}

bool RecordedScans::fill() {
  TimeNs host_ns = 0;
  while (ready_.empty()) {
    if (!reader_.next(host_ns, chunk_)) {
      if (!reader_.error().empty()) throw std::runtime_error(reader_.error());
      return false;
    }
    decoded_.clear();
    stream_.add(chunk_, host_ns, decoded_);
    for (LaserScan& s : decoded_) ready_.push_back(std::move(s));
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
