#include "motl/daemon/test_hooks.hpp"

#include <chrono>
#include <filesystem>
#include <thread>

namespace motl::daemon {

namespace {

struct StallHook {
  std::string point, file;
};
StallHook stall_hook;  // written by set_test_stall before any thread, read-only after

}  // namespace

void set_test_stall(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  stall_hook = colon == std::string::npos ? StallHook{} : StallHook{spec.substr(0, colon), spec.substr(colon + 1)};
}

void stall_while_asked(const char* point, const std::atomic<bool>* stop) {
  if (stall_hook.point.empty() || stall_hook.point != point) return;
  std::error_code ec;
  while ((stop == nullptr || !stop->load()) && std::filesystem::exists(stall_hook.file, ec))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace motl::daemon
