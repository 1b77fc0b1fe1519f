#include "sim_driver.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "motl/sim/xtion_wire.hpp"
#include "sim_device.hpp"
#include "sim_socket.hpp"

namespace motl_sim_openni {

namespace wire = motl::sim::xtion_wire;

std::string socket_path_of(const char* uri) {
  if (uri == nullptr) return {};
  const std::size_t prefix = std::strlen(kUriPrefix);
  if (std::strncmp(uri, kUriPrefix, prefix) != 0 || uri[prefix] != '/') return {};
  return std::string(uri + prefix);
}

std::size_t SimDriver::endpoint_of(const std::string& uri, const std::string& path) {
  for (std::size_t i = 0; i < endpoints_.size(); ++i) {
    if (uri == endpoints_[i].info.uri) return i;
  }
  Endpoint e;
  e.socket_path = path;
  std::snprintf(e.info.uri, sizeof e.info.uri, "%s", uri.c_str());
  std::snprintf(e.info.vendor, sizeof e.info.vendor, "%s", "MOTL");
  std::snprintf(e.info.name, sizeof e.info.name, "%s", "Xtion PRO LIVE (MOTL simulator)");
  e.info.usbVendorId = static_cast<uint16_t>(kUsbVendorId);
  e.info.usbProductId = static_cast<uint16_t>(kUsbProductId);
  endpoints_.push_back(e);
  return endpoints_.size() - 1;
}

OniStatus SimDriver::initialize(oni::driver::DeviceConnectedCallback connected,
                                oni::driver::DeviceDisconnectedCallback disconnected,
                                oni::driver::DeviceStateChangedCallback state_changed, void* cookie) {
  const OniStatus status = DriverBase::initialize(connected, disconnected, state_changed, cookie);
  if (status != ONI_STATUS_OK) return status;
  const char* env = std::getenv(kSocketEnv);
  OniDeviceInfo info{};
  bool report = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    initialized_ = true;
    stopping_ = false;
    if (env != nullptr && env[0] == '/' && std::strlen(kUriPrefix) + std::strlen(env) < sizeof info.uri) {
      Endpoint& e = endpoints_[endpoint_of(std::string(kUriPrefix) + env, env)];
      if (socket_exists(e.socket_path)) {
        e.present = report = true;
        info = e.info;
      }
    }
  }
  // Listed by enumerateDevices from the start when the server is already up.
  if (report) deviceConnected(&info);
  watcher_ = std::thread([this] { watch(); });
  return ONI_STATUS_OK;
}

OniStatus SimDriver::tryDevice(const char* uri) {
  const std::string path = socket_path_of(uri);
  if (path.empty() || std::strlen(uri) >= sizeof(OniDeviceInfo{}.uri)) return ONI_STATUS_ERROR;
  OniDeviceInfo info{};
  std::size_t index;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    index = endpoint_of(uri, path);
    Endpoint& e = endpoints_[index];
    if (e.present) return ONI_STATUS_OK;
    if (e.busy || !socket_exists(path)) return ONI_STATUS_ERROR;  // the watcher reports it when it appears
    e.present = e.busy = true;
    info = e.info;
  }
  deviceConnected(&info);
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_[index].busy = false;
  return ONI_STATUS_OK;
}

oni::driver::DeviceBase* SimDriver::deviceOpen(const char* uri, const char* /*mode*/) {
  const std::string path = socket_path_of(uri);
  if (path.empty()) return nullptr;
  std::size_t index;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    index = endpoint_of(uri, path);
    if (!endpoints_[index].present) return nullptr;
  }
  const int fd = connect_unix(path);
  if (fd < 0) {
    getServices().errorLoggerAppend("motl-sim: cannot connect to %s", path.c_str());
    return nullptr;
  }
  std::uint8_t bytes[wire::kHelloBytes];
  wire::Hello hello;
  const std::atomic<bool> never{false};
  if (read_exact(fd, bytes, sizeof bytes, kHelloTimeoutMs, never) != ReadResult::kOk ||
      wire::decode_hello(bytes, hello) != wire::DecodeError::kNone) {
    getServices().errorLoggerAppend("motl-sim: no valid hello from %s", path.c_str());
    ::close(fd);
    return nullptr;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++endpoints_[index].open_devices;
  }
  return new SimDevice(*this, index, fd, hello);
}

void SimDriver::deviceClose(oni::driver::DeviceBase* device) {
  auto* sim = static_cast<SimDevice*>(device);  // every device of this driver is one
  if (sim == nullptr) return;
  const std::size_t index = sim->endpoint();
  delete sim;  // joins its reader
  std::lock_guard<std::mutex> lock(mutex_);
  if (endpoints_[index].open_devices > 0) --endpoints_[index].open_devices;
  cv_.notify_all();
}

void SimDriver::device_lost(std::size_t endpoint) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_[endpoint].lost = true;
  cv_.notify_all();
}

void SimDriver::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!initialized_) return;
    initialized_ = false;
    stopping_ = true;
  }
  cv_.notify_all();
  if (watcher_.joinable()) watcher_.join();
}

void SimDriver::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    // One report at a time, made without the lock; then look again from the start.
    bool reported = false;
    for (std::size_t i = 0; i < endpoints_.size() && !reported; ++i) {
      Endpoint& e = endpoints_[i];
      if (e.busy) continue;
      if (!e.present) e.lost = false;  // a connection that ended after the device was reported gone
      const bool exists = socket_exists(e.socket_path);
      const bool lose = e.present && (e.lost || !exists);
      const bool gain = !e.present && exists;
      if (stopping_ || (!lose && !gain)) continue;
      e.present = gain;
      e.lost = false;
      e.busy = reported = true;
      const OniDeviceInfo info = e.info;
      lock.unlock();
      if (gain) {
        deviceConnected(&info);
      } else {
        deviceDisconnected(&info);
      }
      lock.lock();
      endpoints_[i].busy = false;
    }
    if (!reported) cv_.wait_for(lock, std::chrono::milliseconds(kWatchMs));
  }
}

}  // namespace motl_sim_openni

ONI_EXPORT_DRIVER(motl_sim_openni::SimDriver)
