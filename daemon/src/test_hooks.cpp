#include "motl/daemon/test_hooks.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>

namespace motl::daemon {

void stall_while_asked(const char* point, const std::atomic<bool>* stop) {
  static const std::pair<std::string, std::string> hook = [] {
    const char* v = std::getenv("MOTL_TEST_STALL");
    const std::string text = v == nullptr ? "" : v;
    const std::size_t colon = text.find(':');
    return colon == std::string::npos ? std::pair<std::string, std::string>{}
                                      : std::pair<std::string, std::string>{text.substr(0, colon), text.substr(colon + 1)};
  }();
  if (hook.first.empty() || hook.first != point) return;
  std::error_code ec;
  while ((stop == nullptr || !stop->load()) && std::filesystem::exists(hook.second, ec))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace motl::daemon
