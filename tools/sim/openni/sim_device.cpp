#include "sim_device.hpp"

#include <unistd.h>

#include <cstring>

#include "sim_driver.hpp"
#include "sim_socket.hpp"

namespace motl_sim_openni {

namespace {

// The Xtion PRO LIVE's depth modes (VGA at 30 fps, QVGA at 60 fps).
const OniVideoMode kModes[kModeCount] = {
    {ONI_PIXEL_FORMAT_DEPTH_1_MM, 640, 480, 30},
    {ONI_PIXEL_FORMAT_DEPTH_1_MM, 320, 240, 60},
};

bool same_mode(const OniVideoMode& a, const OniVideoMode& b) {
  return a.pixelFormat == b.pixelFormat && a.resolutionX == b.resolutionX && a.resolutionY == b.resolutionY &&
         a.fps == b.fps;
}

template <typename T>
OniStatus put(const T& value, void* data, int* size) {
  if (data == nullptr || size == nullptr || *size < static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
  std::memcpy(data, &value, sizeof(T));
  *size = static_cast<int>(sizeof(T));
  return ONI_STATUS_OK;
}

}  // namespace

SimStream::SimStream(SimDevice& device, const OniVideoMode& mode, float hfov_rad, float vfov_rad)
    : device_(device), mode_(mode), hfov_rad_(hfov_rad), vfov_rad_(vfov_rad) {}

OniStatus SimStream::start() {
  started_.store(true, std::memory_order_release);
  return ONI_STATUS_OK;
}

void SimStream::stop() {
  // Waits for a frame being raised: none is raised after this returns.
  std::lock_guard<std::mutex> lock(device_.deliver_mutex());
  started_.store(false, std::memory_order_release);
}

OniBool SimStream::isPropertySupported(int id) {
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE:
    case ONI_STREAM_PROPERTY_CROPPING:
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
    case ONI_STREAM_PROPERTY_VERTICAL_FOV:
    case ONI_STREAM_PROPERTY_MAX_VALUE:
    case ONI_STREAM_PROPERTY_MIN_VALUE:
    case ONI_STREAM_PROPERTY_MIRRORING:
    case ONI_STREAM_PROPERTY_STRIDE: return TRUE;
    default: return FALSE;
  }
}

OniStatus SimStream::getProperty(int id, void* data, int* size) {
  OniVideoMode mode;
  {
    std::lock_guard<std::mutex> lock(props_mutex_);
    mode = mode_;
  }
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: return put(mode, data, size);
    case ONI_STREAM_PROPERTY_CROPPING: {
      // OpenNI's player drops every frame of a recording whose stream did not answer this.
      const OniCropping cropping{FALSE, 0, 0, mode.resolutionX, mode.resolutionY};
      return put(cropping, data, size);
    }
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV: return put(hfov_rad_, data, size);
    case ONI_STREAM_PROPERTY_VERTICAL_FOV: return put(vfov_rad_, data, size);
    case ONI_STREAM_PROPERTY_MAX_VALUE: return put(kMaxDepthMm, data, size);
    case ONI_STREAM_PROPERTY_MIN_VALUE: return put(0, data, size);
    case ONI_STREAM_PROPERTY_MIRRORING: return put(OniBool{FALSE}, data, size);
    case ONI_STREAM_PROPERTY_STRIDE:
      return put(mode.resolutionX * static_cast<int>(wire::kBytesPerDepthPixel), data, size);
    default: return ONI_STATUS_NOT_SUPPORTED;
  }
}

OniStatus SimStream::setProperty(int id, const void* data, int size) {
  if (data == nullptr) return ONI_STATUS_BAD_PARAMETER;
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: {
      if (size != static_cast<int>(sizeof(OniVideoMode))) return ONI_STATUS_BAD_PARAMETER;
      OniVideoMode wanted;
      std::memcpy(&wanted, data, sizeof wanted);
      for (std::size_t i = 0; i < kModeCount; ++i) {
        if (same_mode(wanted, kModes[i])) {
          // The server is not told: it keeps sending what it sends, and a client that opened
          // another mode sees frames of the wrong size (which it must refuse).
          std::lock_guard<std::mutex> lock(props_mutex_);
          mode_ = wanted;
          return ONI_STATUS_OK;
        }
      }
      return ONI_STATUS_NOT_SUPPORTED;
    }
    case ONI_STREAM_PROPERTY_CROPPING: {
      if (size != static_cast<int>(sizeof(OniCropping))) return ONI_STATUS_BAD_PARAMETER;
      OniCropping cropping;
      std::memcpy(&cropping, data, sizeof cropping);
      return cropping.enabled ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    }
    case ONI_STREAM_PROPERTY_MIRRORING: {
      if (size != static_cast<int>(sizeof(OniBool))) return ONI_STATUS_BAD_PARAMETER;
      OniBool mirror;
      std::memcpy(&mirror, data, sizeof mirror);
      return mirror ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;  // frames are sent unmirrored
    }
    default: return ONI_STATUS_NOT_SUPPORTED;
  }
}

void SimStream::deliver(const wire::FrameHeader& header, const std::uint8_t* payload) {
  if (!started_.load(std::memory_order_acquire)) return;
  int fps;
  {
    std::lock_guard<std::mutex> lock(props_mutex_);
    fps = mode_.fps;
  }
  OniFrame* frame = getServices().acquireFrame();
  if (frame == nullptr) return;
  if (frame->data == nullptr || frame->dataSize < static_cast<int>(header.payload_bytes)) {
    getServices().releaseFrame(frame);
    return;
  }
  std::memcpy(frame->data, payload, header.payload_bytes);
  frame->dataSize = static_cast<int>(header.payload_bytes);
  frame->sensorType = ONI_SENSOR_DEPTH;
  frame->timestamp = header.timestamp_us;
  frame->frameIndex = static_cast<int>(header.index & 0x7fffffffu);
  frame->width = static_cast<int>(header.width_px);
  frame->height = static_cast<int>(header.height_px);
  // The pixel format as sent (decode_frame_header bounded it to OniPixelFormat's range).
  frame->videoMode.pixelFormat = static_cast<OniPixelFormat>(header.pixel_format);
  frame->videoMode.resolutionX = frame->width;
  frame->videoMode.resolutionY = frame->height;
  frame->videoMode.fps = fps;
  frame->croppingEnabled = FALSE;
  frame->cropOriginX = 0;
  frame->cropOriginY = 0;
  frame->stride = static_cast<int>(header.stride_bytes);
  raiseNewFrame(frame);
  getServices().releaseFrame(frame);
}

const OniVideoMode* SimDevice::modes() { return kModes; }

SimDevice::SimDevice(SimDriver& driver, std::size_t endpoint, int fd, const wire::Hello& hello)
    : driver_(driver), endpoint_(endpoint), fd_(fd), hello_(hello), initial_mode_(kModes[0]),
      payload_(wire::kMaxPayloadBytes) {
  for (const OniVideoMode& mode : kModes) {
    if (mode.resolutionX == static_cast<int>(hello.width_px) && mode.resolutionY == static_cast<int>(hello.height_px) &&
        mode.fps == static_cast<int>(hello.fps)) {
      initial_mode_ = mode;
    }
  }
  sensor_info_.sensorType = ONI_SENSOR_DEPTH;
  sensor_info_.numSupportedVideoModes = static_cast<int>(kModeCount);
  sensor_info_.pSupportedVideoModes = const_cast<OniVideoMode*>(kModes);
  reader_ = std::thread([this] { read_loop(); });
}

SimDevice::~SimDevice() {
  stop_.store(true, std::memory_order_release);
  if (reader_.joinable()) reader_.join();
  ::close(fd_);
  std::lock_guard<std::mutex> lock(deliver_mutex_);
  delete stream_;  // OpenNI destroys its streams first; this is for one it left behind
  stream_ = nullptr;
}

OniStatus SimDevice::getSensorInfoList(OniSensorInfo** infos, int* count) {
  if (infos == nullptr || count == nullptr) return ONI_STATUS_BAD_PARAMETER;
  *infos = &sensor_info_;
  *count = 1;
  return ONI_STATUS_OK;
}

oni::driver::StreamBase* SimDevice::createStream(OniSensorType type) {
  if (type != ONI_SENSOR_DEPTH) return nullptr;
  std::lock_guard<std::mutex> lock(deliver_mutex_);
  if (stream_ != nullptr) return nullptr;  // one depth stream a device
  stream_ = new SimStream(*this, initial_mode_, hello_.hfov_rad, hello_.vfov_rad);
  return stream_;
}

void SimDevice::destroyStream(oni::driver::StreamBase* stream) {
  std::lock_guard<std::mutex> lock(deliver_mutex_);
  if (stream != stream_) return;
  delete stream_;
  stream_ = nullptr;
}

OniBool SimDevice::isPropertySupported(int id) { return id == ONI_DEVICE_PROPERTY_SERIAL_NUMBER ? TRUE : FALSE; }

OniStatus SimDevice::getProperty(int id, void* data, int* size) {
  if (id != ONI_DEVICE_PROPERTY_SERIAL_NUMBER) return ONI_STATUS_NOT_SUPPORTED;
  if (data == nullptr || size == nullptr || *size <= static_cast<int>(hello_.serial.size())) {
    return ONI_STATUS_BAD_PARAMETER;
  }
  std::memcpy(data, hello_.serial.c_str(), hello_.serial.size() + 1);
  *size = static_cast<int>(hello_.serial.size() + 1);
  return ONI_STATUS_OK;
}

void SimDevice::read_loop() {
  std::uint8_t header_bytes[wire::kFrameHeaderBytes];
  wire::FrameHeader header;
  for (;;) {
    // No deadline between frames: a silent server is the client's frame timeout to notice.
    ReadResult r = read_exact(fd_, header_bytes, sizeof header_bytes, -1, stop_);
    if (r != ReadResult::kOk) break;
    if (wire::decode_frame_header(header_bytes, header) != wire::DecodeError::kNone) break;
    r = read_exact(fd_, payload_.data(), header.payload_bytes, -1, stop_);
    if (r != ReadResult::kOk) break;
    std::lock_guard<std::mutex> lock(deliver_mutex_);
    if (stream_ != nullptr) stream_->deliver(header, payload_.data());
  }
  if (!stop_.load(std::memory_order_acquire)) driver_.device_lost(endpoint_);
}

}  // namespace motl_sim_openni
