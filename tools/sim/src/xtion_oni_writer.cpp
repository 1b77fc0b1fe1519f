// .oni recording through the simulated Xtion and OpenNI's recorder (see the header for why each
// wait is there).

#include "motl/sim/xtion_oni_writer.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <OpenNI.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "motl/drivers/xtion_client.hpp"
#include "motl/sim/xtion_server.hpp"

namespace motl::sim {

namespace {

// The .oni container as OpenNI 2's recorder writes it (OpenNI2 Source/Core/OniDataRecords.h):
// a file header, then records, each a header {magic, type, node id, fields size (header
// included), payload size, undo position} followed by its fields and payload.
constexpr std::size_t kOniFileHeaderBytes = 24;
constexpr std::size_t kOniRecordHeaderBytes = 28;
constexpr std::size_t kOniRecordTypeOffset = 4;
constexpr std::size_t kOniFieldsSizeOffset = 12;
constexpr std::size_t kOniPayloadSizeOffset = 16;
constexpr std::uint32_t kOniRecordMagic = 0x0052494E;  // "NIR\0"
constexpr std::uint32_t kOniNodeDataBegin = 0x08;      // written when the recorder has started
constexpr std::uint32_t kOniNewData = 0x0A;            // one per recorded frame
constexpr auto kFilePoll = std::chrono::milliseconds(2);

// Whether the file at `path` holds a complete record of `type` (read while the recorder writes:
// a record cut at the end of what is there yet does not count).
bool has_record(const std::string& path, std::uint32_t type) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = kOniFileHeaderBytes;
  while (pos + kOniRecordHeaderBytes <= bytes.size()) {
    std::uint32_t magic, record_type, fields, payload;
    std::memcpy(&magic, bytes.data() + pos, 4);
    std::memcpy(&record_type, bytes.data() + pos + kOniRecordTypeOffset, 4);
    std::memcpy(&fields, bytes.data() + pos + kOniFieldsSizeOffset, 4);
    std::memcpy(&payload, bytes.data() + pos + kOniPayloadSizeOffset, 4);
    if (magic != kOniRecordMagic || fields < kOniRecordHeaderBytes) return false;
    const std::size_t end = pos + fields + payload;
    if (end > bytes.size()) return false;
    if (record_type == type) return true;
    pos = end;
  }
  return false;
}

template <typename Condition>
bool poll_until(std::chrono::milliseconds timeout, Condition condition) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(kFilePoll);
  }
  return true;
}

}  // namespace

struct OniWriter::Impl {
  std::string path;
  OniWriterOptions options;
  std::string dir;
  // Declared before the session: the server outlives OpenNI (no socket vanishes while it shuts
  // down, see the plugin's driver).
  std::unique_ptr<XtionServer> server;
  std::unique_ptr<xtion::OpenNiSession> session;
  openni::Device device;
  openni::VideoStream stream;
  openni::Recorder recorder;
  openni::VideoFrameRef frame;
  bool closed = false;
  std::size_t written = 0;
  std::uint32_t next_index = 0;  // the server's frame index of the next frame offered

  [[noreturn]] void fail(const std::string& what) {
    const std::string detail = openni::OpenNI::getExtendedError();
    throw std::runtime_error("oni writer: " + path + ": " + what + (detail.empty() ? "" : " (" + detail + ")"));
  }
  // Offers one frame and waits until OpenNI raised it.
  bool offer(const DepthImage& image, std::uint64_t timestamp_us);
  void finish();
};

bool OniWriter::Impl::offer(const DepthImage& image, std::uint64_t timestamp_us) {
  const int index = static_cast<int>(next_index++);
  if (!server->send(image, timestamp_us)) return false;
  // The frame is raised (and so queued by the recorder) once it is readable here. One frame is
  // in flight at a time, so the frame read is that one. Read on the caller's thread: OpenNI's own
  // threads must not call OpenNI (see xtion_client.hpp).
  openni::VideoStream* streams[] = {&stream};
  int ready = -1;
  if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, static_cast<int>(options.frame_timeout.count())) !=
          openni::STATUS_OK ||
      stream.readFrame(&frame) != openni::STATUS_OK) {
    return false;
  }
  const bool ours = frame.getFrameIndex() == index;
  frame.release();
  return ours;
}

void OniWriter::Impl::finish() {
  if (closed) return;
  closed = true;
  if (recorder.isValid()) {
    recorder.stop();
    recorder.destroy();  // writes what it queued, then the seek table and the end record
  }
  frame.release();
  if (stream.isValid()) {
    stream.stop();
    stream.destroy();
  }
  if (device.isValid()) device.close();
  session.reset();
  server.reset();
  std::error_code ignored;
  if (!dir.empty()) std::filesystem::remove_all(dir, ignored);
}

OniWriter::OniWriter(std::string path, OniWriterOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = std::move(path);
  m.options = std::move(options);
  const bool vga = m.options.width == 640 && m.options.height == 480 && m.options.fps == 30;
  const bool qvga = m.options.width == 320 && m.options.height == 240 && m.options.fps == 60;
  if (!vga && !qvga) throw std::invalid_argument("oni writer: the Xtion records 640x480@30 or 320x240@60");
  try {
    char dir_template[] = "/tmp/motl-oni-XXXXXX";
    if (::mkdtemp(dir_template) == nullptr) throw std::runtime_error("oni writer: cannot create a socket directory");
    m.dir = dir_template;
    XtionServerOptions server;
    server.socket_path = m.dir + "/xtion.sock";
    server.pacing = XtionPacing::kLossless;
    server.lossless_timeout_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(m.options.frame_timeout).count();
    server.hello.width_px = static_cast<std::uint32_t>(m.options.width);
    server.hello.height_px = static_cast<std::uint32_t>(m.options.height);
    server.hello.fps = static_cast<std::uint32_t>(m.options.fps);
    server.hello.hfov_rad = m.options.hfov_rad;
    server.hello.vfov_rad = m.options.vfov_rad;
    server.hello.serial = m.options.serial;
    m.server = std::make_unique<XtionServer>(server);
    m.session = std::make_unique<xtion::OpenNiSession>();
    if (m.device.open(m.server->uri().c_str()) != openni::STATUS_OK) {
      m.fail("cannot open the simulated Xtion " + m.server->uri() +
             " (is MOTL's OpenNI2 driver where libOpenNI2 looks? build-tree programs need motl_use_openni2)");
    }
    if (m.stream.create(m.device, openni::SENSOR_DEPTH) != openni::STATUS_OK) m.fail("no depth stream");
    openni::VideoMode mode;
    mode.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
    mode.setResolution(m.options.width, m.options.height);
    mode.setFps(m.options.fps);
    if (m.stream.setVideoMode(mode) != openni::STATUS_OK) m.fail("mode refused");
    if (m.recorder.create(m.path.c_str()) != openni::STATUS_OK) m.fail("cannot create the recording");
    if (m.recorder.attach(m.stream, false) != openni::STATUS_OK) m.fail("cannot attach the recorder");
    if (m.recorder.start() != openni::STATUS_OK) m.fail("cannot start the recorder");
    if (m.stream.start() != openni::STATUS_OK) m.fail("cannot start the depth stream");
    if (!poll_until(m.options.frame_timeout, [&] { return has_record(m.path, kOniNodeDataBegin); })) {
      m.fail("the recorder did not start");
    }
  } catch (...) {
    m.finish();
    throw;
  }
}

OniWriter::~OniWriter() {
  try {
    impl_->finish();
  } catch (...) {
  }
}

void OniWriter::write(const DepthImage& image, std::uint64_t device_timestamp_us) {
  Impl& m = *impl_;
  if (m.closed) throw std::runtime_error("oni writer: " + m.path + " is closed");
  if (image.width != m.options.width || image.height != m.options.height ||
      image.depth_mm.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    throw std::invalid_argument("oni writer: a frame of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " in a " + std::to_string(m.options.width) + "x" +
                                std::to_string(m.options.height) + " recording");
  }
  if (std::any_of(image.depth_mm.begin(), image.depth_mm.end(),
                  [](std::uint16_t d) { return d >= kMaxRecordableDepthMm; })) {
    throw std::invalid_argument("oni writer: a pixel at or beyond " + std::to_string(kMaxRecordableDepthMm) + " mm");
  }
  if (!m.offer(image, device_timestamp_us)) {
    m.fail("frame " + std::to_string(m.written) + " did not reach the recorder");
  }
  if (m.written == 0 && !poll_until(m.options.frame_timeout, [&] { return has_record(m.path, kOniNewData); })) {
    // The recorder had written its data-begin record but not yet switched to recording when the
    // frame came: it ignored it. It records from now on.
    if (!m.offer(image, device_timestamp_us) ||
        !poll_until(m.options.frame_timeout, [&] { return has_record(m.path, kOniNewData); })) {
      m.fail("the recorder records no frame");
    }
  }
  ++m.written;
}

void OniWriter::close() { impl_->finish(); }

std::size_t OniWriter::frames_written() const { return impl_->written; }

}  // namespace motl::sim
