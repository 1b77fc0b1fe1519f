#pragma once
// The 2D LiDAR scans of a recording directory (tools/sim/FORMATS.md): DIR/hokuyo.scip decoded by
// motld's own receive path (hokuyo::Stream) from the recorded bytes and host receive times, so
// `motl run` and `motl eval` see exactly the scans motld would; or, when there is no hokuyo.scip,
// DIR/laser_scans.bin (scans imported from a ROS bag's sensor_msgs/LaserScan). Streaming; owned
// by one thread.

#include <cstddef>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "motl/core/laser_scan.hpp"
#include "motl/drivers/hokuyo_stream.hpp"
#include "motl/drivers/scip_recording.hpp"
#include "record_file.hpp"

namespace motl::tools {

class RecordedScans {
 public:
  // Throws std::runtime_error when neither file exists or the one there cannot be opened.
  explicit RecordedScans(const std::string& recording_dir);
  // The next scan in recording order; false at the end. Throws std::runtime_error naming the file,
  // the record and the byte offset when a record is truncated or corrupt. Garbled SCIP inside a
  // record is the stream's to count (counters()), as it would be live.
  bool next(LaserScan& out);
  // The first scan's stamp without consuming it; false at the end.
  bool peek_stamp(TimeNs& stamp_ns);
  const hokuyo::StreamCounters& counters() const { return stream_.counters(); }

  static bool exists(const std::string& recording_dir);

 private:
  bool fill();

  bool fill_scip();
  bool fill_file();

  std::string path_;
  std::unique_ptr<ScipRecordingReader> reader_;  // hokuyo.scip
  std::unique_ptr<RecordFileReader> file_;       // or laser_scans.bin
  std::vector<std::uint8_t> record_;
  hokuyo::Stream stream_;
  std::vector<LaserScan> decoded_;
  std::deque<LaserScan> ready_;
  std::string chunk_;
};

}  // namespace motl::tools
