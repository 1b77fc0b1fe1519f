#pragma once
// The Xtion depth frames of a recording directory (DIR/xtion.oni, read through OpenNI2's player,
// and DIR/xtion_frames.csv, the host time each frame arrived; tools/sim/FORMATS.md), stamped on
// the host timeline as motld's OpenNI2 client stamps them: the device clock mapped with an
// OffsetEstimator from the arrival times. So `motl run` and `motl eval` see the frames motld
// would. Or, when there is no xtion.oni, DIR/depth_frames.bin (frames imported from a ROS bag's
// sensor_msgs/Image, already on the host timeline, with the bag's intrinsics). Streaming, one
// frame ahead; owned by one thread.

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/clock_sync.hpp"
#include "motl/core/depth_image.hpp"
#include "motl/drivers/oni_file.hpp"
#include "record_file.hpp"

namespace motl::tools {

class RecordedDepth {
 public:
  // Throws std::runtime_error naming the file when one is missing or unreadable.
  explicit RecordedDepth(const std::string& recording_dir);
  // The next frame in recording order; false at the end. Throws std::runtime_error naming the
  // file and line when xtion_frames.csv is malformed or holds fewer frames than xtion.oni, or the
  // file, record and byte offset when a record of depth_frames.bin is truncated or corrupt.
  bool next(DepthImage& out);
  // The next frame's stamp without consuming it; false at the end.
  bool peek_stamp(TimeNs& stamp_ns);
  // Of the frame the last next() returned: the camera's counter as the .oni holds it (0 at the
  // first frame) and the recorded host receive time. From depth_frames.bin: the stamp less the
  // first frame's, and the stamp.
  std::uint64_t device_timestamp_us() const { return device_us_; }
  TimeNs receive_ns() const { return receive_ns_; }
  // From xtion.oni's stream, or depth_frames.bin's first frame (fps from its first two stamps).
  int width() const { return width_; }
  int height() const { return height_; }
  int fps() const { return fps_; }

  static bool exists(const std::string& recording_dir);

 private:
  bool fill();
  bool fill_oni();
  bool fill_file();

  std::string csv_path_;
  std::unique_ptr<xtion::OniReader> reader_;  // xtion.oni
  std::unique_ptr<RecordFileReader> file_;    // or depth_frames.bin
  std::vector<std::uint8_t> record_;
  TimeNs first_stamp_ns_ = 0;
  bool have_first_ = false;
  int width_ = 0, height_ = 0, fps_ = 0;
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
