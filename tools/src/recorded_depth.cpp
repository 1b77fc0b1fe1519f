#include "recorded_depth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "motl/core/depth_frame_codec.hpp"

namespace motl::tools {

namespace {

std::string oni_path(const std::string& dir) { return (std::filesystem::path(dir) / "xtion.oni").string(); }
std::string csv_path(const std::string& dir) { return (std::filesystem::path(dir) / "xtion_frames.csv").string(); }
std::string file_path(const std::string& dir) { return (std::filesystem::path(dir) / "depth_frames.bin").string(); }
bool is_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
std::unique_ptr<RecordFileReader> open_file(const std::string& path) {
  return std::make_unique<RecordFileReader>(path, kMaxDepthFrameRecordBytes, check_depth_frame_file_header,
                                            depth_frame_record_crc);
}

}  // namespace

bool RecordedDepth::exists(const std::string& recording_dir) {
  return (is_file(oni_path(recording_dir)) && is_file(csv_path(recording_dir))) || is_file(file_path(recording_dir));
}

RecordedDepth::RecordedDepth(const std::string& recording_dir) : csv_path_(csv_path(recording_dir)) {
  if (is_file(oni_path(recording_dir)) || !is_file(file_path(recording_dir))) {
    reader_ = std::make_unique<xtion::OniReader>(oni_path(recording_dir));
    width_ = reader_->width();
    height_ = reader_->height();
    fps_ = reader_->fps();
    csv_.open(csv_path_, std::ios::binary);
    if (!csv_) throw std::runtime_error(csv_path_ + ": cannot open");
    std::string header;
    std::getline(csv_, header);
    if (header.rfind("frame,stamp_ns,device_timestamp_us,receive_ns", 0) != 0)
      throw std::runtime_error(csv_path_ + ":1: not an Xtion frame index (expected the header frame,stamp_ns,...)");
    return;
  }
  // The size and rate of the first two frames (a second reader, so the stream starts at frame 0).
  const std::unique_ptr<RecordFileReader> peek = open_file(file_path(recording_dir));
  file_ = open_file(file_path(recording_dir));
  DepthImage first, second;
  std::vector<std::uint8_t> bytes;
  const auto decode = [&](DepthImage& out) {
    if (!peek->next(bytes)) return false;
    try {
      out = decode_depth_frame(bytes.data(), bytes.size());
    } catch (const DepthFrameFormatError& e) {
      peek->fail(e.what());
    }
    return true;
  };
  if (decode(first)) {
    width_ = first.width;
    height_ = first.height;
    fps_ = 30;  // the Xtion's, for a file of one frame
    if (decode(second) && second.stamp_ns > first.stamp_ns)
      fps_ = static_cast<int>(std::lround(1e9 / static_cast<double>(second.stamp_ns - first.stamp_ns)));
    fps_ = std::max(1, fps_);
  }
}

bool RecordedDepth::fill() {
  if (have_ahead_) return true;
  if (done_) return false;
  if (!(reader_ ? fill_oni() : fill_file())) {
    done_ = true;
    return false;
  }
  have_ahead_ = true;
  return true;
}

bool RecordedDepth::fill_file() {
  if (!file_->next(record_)) return false;
  try {
    ahead_ = decode_depth_frame(record_.data(), record_.size());
  } catch (const DepthFrameFormatError& e) {
    file_->fail(e.what());
  }
  if (!have_first_) {
    first_stamp_ns_ = ahead_.stamp_ns;
    have_first_ = true;
  }
  ahead_device_us_ = static_cast<std::uint64_t>(std::max<TimeNs>(0, ahead_.stamp_ns - first_stamp_ns_) / kNsPerUs);
  ahead_receive_ns_ = ahead_.stamp_ns;
  return true;
}

bool RecordedDepth::fill_oni() {
  std::uint64_t device_us = 0;
  if (!reader_->next(ahead_, &device_us)) return false;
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
