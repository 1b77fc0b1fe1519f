// .oni playback, frame by frame, through OpenNI2's file driver in manual mode.

#include "motl/drivers/oni_file.hpp"

#include <OpenNI.h>

#include <stdexcept>

#include "motl/drivers/xtion_client.hpp"

namespace motl::xtion {

namespace {
constexpr float kManualSpeed = -1.0f;  // PlaybackControl: a frame each time one is waited for
}  // namespace

struct OniReader::Impl {
  OpenNiSession session;
  std::string path;
  std::chrono::milliseconds frame_timeout;
  openni::Device device;
  openni::VideoStream stream;
  openni::VideoFrameRef frame;
  std::size_t count = 0;
  std::size_t read = 0;
  int width = 0;
  int height = 0;
  int fps = 0;
  CameraIntrinsics intrinsics;

  ~Impl() {
    frame.release();
    if (stream.isValid()) {
      stream.stop();
      stream.destroy();
    }
    if (device.isValid()) device.close();
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("oni: " + path + ": " + what + " (" + openni::OpenNI::getExtendedError() + ")");
  }
};

OniReader::OniReader(const std::string& path, std::chrono::milliseconds frame_timeout)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.frame_timeout = frame_timeout;
  if (m.device.open(path.c_str()) != openni::STATUS_OK) m.fail("cannot open");
  if (!m.device.isFile() || m.device.getPlaybackControl() == nullptr) m.fail("not a recording");
  openni::PlaybackControl& playback = *m.device.getPlaybackControl();
  // Repeat on, though next() stops at the last frame: with repeat off, once the last frame is
  // read libOniFile's player thread spins at the end of the file, walking its stream list
  // unlocked, while closing deletes the stream from that list (a use-after-free, seen as a
  // segfault at close about 1 run in 30 on a busy machine). With repeat on it rewinds and waits
  // for the next manual trigger, which never comes, and the close finds it parked.
  if (playback.setRepeatEnabled(true) != openni::STATUS_OK || playback.setSpeed(kManualSpeed) != openni::STATUS_OK) {
    m.fail("cannot set manual playback");
  }
  if (m.stream.create(m.device, openni::SENSOR_DEPTH) != openni::STATUS_OK) m.fail("no depth stream");
  const openni::VideoMode mode = m.stream.getVideoMode();
  if (mode.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM) m.fail("depth is not in DEPTH_1_MM");
  m.width = mode.getResolutionX();
  m.height = mode.getResolutionY();
  m.fps = mode.getFps();
  const int frames = playback.getNumberOfFrames(m.stream);
  if (frames < 0) m.fail("no frame count");
  m.count = static_cast<std::size_t>(frames);
  double hfov = m.stream.getHorizontalFieldOfView();
  double vfov = m.stream.getVerticalFieldOfView();
  if (!(hfov > 0.0 && vfov > 0.0)) {
    hfov = kNominalHfovRad;
    vfov = kNominalVfovRad;
  }
  m.intrinsics = intrinsics_from_fov(m.width, m.height, hfov, vfov);
  if (m.stream.start() != openni::STATUS_OK) m.fail("cannot start the depth stream");
}

OniReader::~OniReader() = default;

std::size_t OniReader::frame_count() const { return impl_->count; }
int OniReader::width() const { return impl_->width; }
int OniReader::height() const { return impl_->height; }
int OniReader::fps() const { return impl_->fps; }
CameraIntrinsics OniReader::intrinsics() const { return impl_->intrinsics; }

bool OniReader::next(DepthImage& out, std::uint64_t* device_timestamp_us) {
  Impl& m = *impl_;
  if (m.read >= m.count) return false;
  openni::VideoStream* streams[] = {&m.stream};
  int ready = -1;
  if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, static_cast<int>(m.frame_timeout.count())) !=
      openni::STATUS_OK) {
    m.fail("frame " + std::to_string(m.read) + " of " + std::to_string(m.count) + " did not come");
  }
  if (m.stream.readFrame(&m.frame) != openni::STATUS_OK) m.fail("cannot read frame " + std::to_string(m.read));
  FrameView view;
  view.pixel_format = static_cast<int>(m.frame.getVideoMode().getPixelFormat());
  view.width = m.frame.getWidth();
  view.height = m.frame.getHeight();
  view.stride_bytes = m.frame.getStrideInBytes();
  view.data_bytes = m.frame.getDataSize();
  view.data = m.frame.getData();
  Refusal why;
  if (!check_frame(view, m.width, m.height, why)) {
    m.fail("frame " + std::to_string(m.read) + " refused: " + to_string(why));
  }
  out.width = m.width;
  out.height = m.height;
  out.intrinsics = m.intrinsics;
  out.depth_mm.resize(static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height));
  copy_depth(view, out);
  out.sequence = m.read;
  out.stamp_ns = static_cast<TimeNs>(m.frame.getTimestamp()) * kNsPerUs;
  if (device_timestamp_us != nullptr) *device_timestamp_us = m.frame.getTimestamp();
  m.frame.release();
  ++m.read;
  return true;
}

}  // namespace motl::xtion
