#include "motl/daemon/log_format.hpp"

#include <string>

#include <spdlog/pattern_formatter.h>

namespace motl::daemon {
namespace {

// %* in the pattern: the line's syslog priority.
class PriorityFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    const std::string digit = std::to_string(journal_priority(msg.level));
    dest.append(digit.data(), digit.data() + digit.size());
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<PriorityFlag>(); }
};

}  // namespace

int journal_priority(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::critical: return 2;
    case spdlog::level::err: return 3;
    case spdlog::level::warn: return 4;
    case spdlog::level::info: return 6;
    default: return 7;
  }
}

std::unique_ptr<spdlog::formatter> log_formatter(bool journal) {
  auto f = std::make_unique<spdlog::pattern_formatter>();
  if (journal) {
    f->add_flag<PriorityFlag>('*').set_pattern("<%*>[%l] %v");
  } else {
    f->set_pattern("%Y-%m-%d %H:%M:%S.%e [%^%l%$] %v");
  }
  return f;
}

}  // namespace motl::daemon
