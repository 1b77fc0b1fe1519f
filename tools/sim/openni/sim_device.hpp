#pragma once
// The simulated Xtion as OpenNI2 sees it: one device per connection to the simulator's socket,
// with one depth sensor (the Xtion PRO LIVE's two depth modes) and its stream.
//
// The device reads the socket on its own thread from open to close (the hello was read by the
// driver before): each frame is raised on the depth stream while that stream is started, exactly
// as the server sent it (size, pixel format and stride included, see xtion_wire.hpp), with the
// wire's frame index and device timestamp; frames that come while no stream runs are read and
// discarded. EOF, a socket error or a header that cannot be framed ends the connection: the
// reader stops raising and tells the driver, which reports the device disconnected.
//
// Threading: OpenNI calls the device and stream from its own threads; the reader is the only
// thread that raises frames. deliver_mutex_ is held while a frame is raised and by stop() and
// destroyStream(), so no frame is raised on a stopped or destroyed stream. Property calls never
// take it: OpenNI's recorder reads stream properties on its thread while holding a lock that
// raising a frame also takes.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "motl/sim/xtion_wire.hpp"
#include "oni_driver_api.hpp"

namespace motl_sim_openni {

namespace wire = motl::sim::xtion_wire;

// MAX_VALUE, as a PS1080 reports it. OpenNI's recorder sizes its depth codec's value table
// with it: recorded pixels must stay below.
inline constexpr int kMaxDepthMm = 10000;
inline constexpr std::size_t kModeCount = 2;

class SimDriver;
class SimDevice;

class SimStream final : public oni::driver::StreamBase {
 public:
  SimStream(SimDevice& device, const OniVideoMode& mode, float hfov_rad, float vfov_rad);

  OniStatus start() override;
  void stop() override;
  // Every frame buffer holds the largest payload the wire allows, so a frame is never cut.
  int getRequiredFrameSize() override { return static_cast<int>(wire::kMaxPayloadBytes); }
  OniStatus getProperty(int id, void* data, int* size) override;
  OniStatus setProperty(int id, const void* data, int size) override;
  OniBool isPropertySupported(int id) override;

  // Reader thread, with the device's deliver mutex held.
  void deliver(const wire::FrameHeader& header, const std::uint8_t* payload);

 private:
  SimDevice& device_;
  std::mutex props_mutex_;  // mode_
  OniVideoMode mode_;
  const float hfov_rad_;
  const float vfov_rad_;
  std::atomic<bool> started_{false};
};

class SimDevice final : public oni::driver::DeviceBase {
 public:
  // Takes `fd`, connected and past the hello, and starts reading it.
  SimDevice(SimDriver& driver, std::size_t endpoint, int fd, const wire::Hello& hello);
  ~SimDevice() override;  // stops and joins the reader, closes the socket
  SimDevice(const SimDevice&) = delete;
  SimDevice& operator=(const SimDevice&) = delete;

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override;
  oni::driver::StreamBase* createStream(OniSensorType type) override;
  void destroyStream(oni::driver::StreamBase* stream) override;
  OniStatus getProperty(int id, void* data, int* size) override;
  OniBool isPropertySupported(int id) override;

  std::mutex& deliver_mutex() { return deliver_mutex_; }
  std::size_t endpoint() const { return endpoint_; }
  static const OniVideoMode* modes();  // kModeCount of them

 private:
  void read_loop();

  SimDriver& driver_;
  const std::size_t endpoint_;
  const int fd_;
  const wire::Hello hello_;
  OniVideoMode initial_mode_;
  OniSensorInfo sensor_info_{};
  std::mutex deliver_mutex_;  // stream_, and every frame raised
  SimStream* stream_ = nullptr;
  std::atomic<bool> stop_{false};
  std::vector<std::uint8_t> payload_;
  std::thread reader_;
};

}  // namespace motl_sim_openni
