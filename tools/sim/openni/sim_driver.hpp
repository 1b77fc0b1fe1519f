#pragma once
// The OpenNI2 driver of the simulated Xtion (libMotlSimXtion.so.0).
//
// Device URI: "motl-sim://xtion" followed by the absolute path of the simulator's socket, e.g.
// "motl-sim://xtion/run/motl/xtion.sock" for the server listening on /run/motl/xtion.sock.
//
// Which devices exist:
//   - MOTL_SIM_XTION_SOCKET=/path/xtion.sock in the environment of the process, read when
//     OpenNI initialises: that device is listed by OpenNI::enumerateDevices() whenever the socket
//     exists (it is there at initialisation, or appears later).
//   - Device::open("motl-sim://xtion/path") of any other socket (tryDevice): from then on that
//     device is watched the same way.
// A device is "connected" while its socket exists. It is reported disconnected when its socket
// disappears (the server unplugged it) or its connection ends (EOF or a socket error while open),
// and connected again once the socket exists again; like a replugged camera, it must then be
// opened anew. All connect/disconnect reports come from one watcher thread (every kWatchMs),
// except the first report of a URI given to tryDevice, which tryDevice makes itself (OpenNI looks
// the device up right after tryDevice returns).
//
// Opening connects to the socket and reads the server's hello (mode, fields of view, serial).
//
// Threading: OpenNI calls the driver from its threads; mutex_ guards the endpoints. It is never
// held while calling into OpenNI (deviceConnected/deviceDisconnected take OpenNI's context lock,
// which OpenNI holds while it calls tryDevice). OpenNI also holds that lock while it shuts the
// driver down, and shutdown() joins the watcher: a report that the watcher had begun in the few
// microseconds before would wait for the lock forever. Reports happen only when a socket
// appears or goes, so an application shuts OpenNI down while its simulator is not changing
// (MOTL's tests stop their clients before their servers).

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "oni_driver_api.hpp"

namespace motl_sim_openni {

inline constexpr const char* kUriPrefix = "motl-sim://xtion";
inline constexpr const char* kSocketEnv = "MOTL_SIM_XTION_SOCKET";
inline constexpr int kWatchMs = 100;
inline constexpr int kHelloTimeoutMs = 2000;
inline constexpr unsigned kUsbVendorId = 0x1d27;   // PrimeSense
inline constexpr unsigned kUsbProductId = 0x0601;  // Xtion PRO LIVE

// The socket path of a motl-sim URI, or "" if `uri` is not one.
std::string socket_path_of(const char* uri);

class SimDriver final : public oni::driver::DriverBase {
 public:
  explicit SimDriver(OniDriverServices* services) : DriverBase(services) {}
  ~SimDriver() override { shutdown(); }

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state_changed, void* cookie) override;
  OniStatus tryDevice(const char* uri) override;
  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* mode) override;
  void deviceClose(oni::driver::DeviceBase* device) override;
  void shutdown() override;  // idempotent

  // A device's reader thread: its connection ended.
  void device_lost(std::size_t endpoint);

 private:
  struct Endpoint {
    std::string socket_path;
    OniDeviceInfo info{};
    bool present = false;  // reported connected (and not disconnected since)
    bool lost = false;     // an open device's connection ended; report it
    bool busy = false;     // a report is being made outside the lock
    int open_devices = 0;
  };

  // Under mutex_. The index of the endpoint of `uri`, created if new.
  std::size_t endpoint_of(const std::string& uri, const std::string& path);
  void watch();

  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Endpoint> endpoints_;  // only appended to: indices stay valid
  bool stopping_ = false;
  bool initialized_ = false;
  std::thread watcher_;
};

}  // namespace motl_sim_openni
