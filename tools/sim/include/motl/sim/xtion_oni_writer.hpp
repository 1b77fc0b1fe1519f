#pragma once
// Writing depth frames into an .oni recording with OpenNI's own recorder (openni::Recorder),
// through the simulated Xtion: a private XtionServer in lossless mode, opened with libOpenNI2
// through MOTL's driver plugin, so the file is what recording the camera would give, and OpenNI's
// player (and xtion::OniReader, and xtion::Client by its path) reads it back.
//
// Every frame written is recorded, in order:
//   - the recorder starts on its own thread and ignores frames until it has, so the writer waits
//     for the recorder's data-begin record in the file before the first frame, and for the first
//     frame's data record after it (sending it again if the recorder had not started after all);
//   - the server is lossless, and each write() returns only once OpenNI raised the frame (the
//     writer read it back from the stream, by its index), which is after the recorder queued it;
//   - close() destroys the recorder, which writes everything it queued before it stops.
// OpenNI's recorder rebases the timestamps: the file's first frame is at 0, the others keep the
// intervals of the device timestamps written.
//
// Pixel values must be below the stream's MAX_VALUE (kMaxRecordableDepthMm): OpenNI's depth codec
// records only values below it.
//
// Needs the plugin: a program using it runs with the build tree's OpenNI2 runtime
// (motl_use_openni2 in CMake) or with MOTL's plugin installed. Thread-compatible; OpenNI is
// called on the thread that constructs and writes, which should be one that lives as long as
// the process uses OpenNI (see xtion_client.hpp on Debian's libOpenNI2 and ended threads).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "motl/core/depth_image.hpp"
#include "motl/sim/xtion_wire.hpp"

namespace motl::sim {

inline constexpr std::uint16_t kMaxRecordableDepthMm = 10000;  // the plugin's MAX_VALUE

struct OniWriterOptions {
  int width = 640;  // 640x480@30 or 320x240@60
  int height = 480;
  int fps = 30;
  float hfov_rad = xtion_wire::Hello{}.hfov_rad;
  float vfov_rad = xtion_wire::Hello{}.vfov_rad;
  std::string serial = "MOTL-SIM-ONI";
  std::chrono::milliseconds frame_timeout{10000};  // for each frame to reach the recorder
};

class OniWriter {
 public:
  // Creates (truncates) `path`. Throws std::runtime_error when the simulated camera cannot be
  // opened (the plugin is not where libOpenNI2 looks), the mode is refused or the recorder
  // cannot start.
  explicit OniWriter(std::string path, OniWriterOptions options = {});
  ~OniWriter();  // close(), errors ignored
  OniWriter(const OniWriter&) = delete;
  OniWriter& operator=(const OniWriter&) = delete;

  // Throws std::invalid_argument for an image of another size or with a pixel >=
  // kMaxRecordableDepthMm, std::runtime_error when the frame does not reach the recorder within
  // frame_timeout, or after close().
  void write(const DepthImage& image, std::uint64_t device_timestamp_us);
  // Finishes the file. Idempotent.
  void close();
  std::size_t frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::sim
