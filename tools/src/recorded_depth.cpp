#include "recorded_depth.hpp"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

namespace motl::tools {

namespace {

std::string oni_path(const std::string& dir) { return (std::filesystem::path(dir) / "xtion.oni").string(); }
std::string csv_path(const std::string& dir) { return (std::filesystem::path(dir) / "xtion_frames.csv").string(); }

}  // namespace

bool RecordedDepth::exists(const std::string& recording_dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(oni_path(recording_dir), ec) &&
         std::filesystem::is_regular_file(csv_path(recording_dir), ec);
}

RecordedDepth::RecordedDepth(const std::string& recording_dir)
    : csv_path_(csv_path(recording_dir)), reader_(oni_path(recording_dir)), csv_(csv_path_, std::ios::binary) {
  if (!csv_) throw std::runtime_error(csv_path_ + ": cannot open");
  std::string header;
  std::getline(csv_, header);
  if (header.rfind("frame,stamp_ns,device_timestamp_us,receive_ns", 0) != 0)
    throw std::runtime_error(csv_path_ + ":1: not an Xtion frame index (expected the header frame,stamp_ns,...)");
}

bool RecordedDepth::fill() {
  if (have_ahead_) return true;
  if (done_) return false;
  std::uint64_t device_us = 0;
  if (!reader_.next(ahead_, &device_us)) {
    done_ = true;
    return false;
  }
  std::string line;
  ++line_;
  if (!std::getline(csv_, line))
    throw std::runtime_error(csv_path_ + ":" + std::to_string(line_) + ": missing (xtion.oni has more frames)");
  unsigned long long frame = 0, recorded_us = 0;
  long long stamp_ns = 0, receive_ns = 0;
  char tail = 0;
  if (std::sscanf(line.c_str(), "%llu,%lld,%llu,%lld%c", &frame, &stamp_ns, &recorded_us, &receive_ns, &tail) != 4)
    throw std::runtime_error(csv_path_ + ":" + std::to_string(line_) + ": malformed line '" + line + "'");
  // OpenNI's recorder rebases the device clock to 0 at the first frame; the offset absorbs it.
  const TimeNs device_ns = static_cast<TimeNs>(device_us) * kNsPerUs;
  ahead_.stamp_ns = device_ns + offset_.update(device_ns, static_cast<TimeNs>(receive_ns));
  ahead_device_us_ = device_us;
  ahead_receive_ns_ = static_cast<TimeNs>(receive_ns);
  have_ahead_ = true;
  return true;
}

bool RecordedDepth::peek_stamp(TimeNs& stamp_ns) {
  if (!fill()) return false;
  stamp_ns = ahead_.stamp_ns;
  return true;
}

bool RecordedDepth::next(DepthImage& out) {
  if (!fill()) return false;
  std::swap(out, ahead_);
  device_us_ = ahead_device_us_;
  receive_ns_ = ahead_receive_ns_;
  have_ahead_ = false;
  return true;
}

}  // namespace motl::tools
