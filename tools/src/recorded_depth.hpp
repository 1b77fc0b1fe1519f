#pragma once
// The Xtion depth frames of a recording directory (DIR/xtion.oni, read through OpenNI2's player,
// and DIR/xtion_frames.csv, the host time each frame arrived; tools/sim/FORMATS.md), stamped on
// the host timeline as motld's OpenNI2 client stamps them: the device clock mapped with an
// OffsetEstimator from the arrival times. So `motl run` and `motl eval` see the frames motld
// would. Streaming, one frame ahead; owned by one thread.

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include "motl/core/clock_sync.hpp"
#include "motl/core/depth_image.hpp"
#include "motl/drivers/oni_file.hpp"

namespace motl::tools {

class RecordedDepth {
 public:
  // Throws std::runtime_error naming the file when one is missing or unreadable.
  explicit RecordedDepth(const std::string& recording_dir);
  // The next frame in recording order; false at the end. Throws std::runtime_error naming the
  // file and line when xtion_frames.csv is malformed or holds fewer frames than xtion.oni.
  bool next(DepthImage& out);
  // The next frame's stamp without consuming it; false at the end.
  bool peek_stamp(TimeNs& stamp_ns);
  std::size_t frame_count() const { return reader_.frame_count(); }
  // Of the frame the last next() returned: the camera's counter as the .oni holds it (0 at the
  // first frame) and the recorded host receive time.
  std::uint64_t device_timestamp_us() const { return device_us_; }
  TimeNs receive_ns() const { return receive_ns_; }
  int width() const { return reader_.width(); }
  int height() const { return reader_.height(); }
  int fps() const { return reader_.fps(); }

  static bool exists(const std::string& recording_dir);

 private:
  bool fill();

  std::string csv_path_;
  xtion::OniReader reader_;
  std::ifstream csv_;
  std::uint64_t line_ = 1;
  OffsetEstimator offset_;
  DepthImage ahead_;
  std::uint64_t ahead_device_us_ = 0, device_us_ = 0;
  TimeNs ahead_receive_ns_ = 0, receive_ns_ = 0;
  bool have_ahead_ = false;
  bool done_ = false;
};

}  // namespace motl::tools
