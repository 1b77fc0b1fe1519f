// motld's log lines: on a terminal with the time; under systemd with the syslog priority journald
// reads from a "<N>" prefix, one line per event.

#include "motl/daemon/log_format.hpp"

#include <regex>
#include <sstream>
#include <string>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <gtest/gtest.h>

namespace motl::daemon {
namespace {

std::string lines(bool journal) {
  std::ostringstream out;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  spdlog::logger logger("test", sink);
  logger.set_formatter(log_formatter(journal));
  logger.set_level(spdlog::level::trace);
  logger.trace("t");
  logger.debug("d");
  logger.info("vlp16: 10 revolutions");
  logger.warn("w");
  logger.error("e");
  logger.critical("c");
  logger.flush();
  return out.str();
}

TEST(LogFormatTest, UnderSystemdEachLineCarriesItsSyslogPriority) {
  EXPECT_EQ(lines(true), "<7>[trace] t\n<7>[debug] d\n<6>[info] vlp16: 10 revolutions\n<4>[warning] w\n<3>[error] e\n"
                         "<2>[critical] c\n");
}

TEST(LogFormatTest, OnATerminalEachLineCarriesTheTime) {
  const std::string text = lines(false);
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} \[info\] vlp16: 10 revolutions$)",
                                                 std::regex::multiline)))
      << text;
  EXPECT_EQ(text.find('<'), std::string::npos);
}

TEST(LogFormatTest, PrioritiesAreSyslogs) {
  EXPECT_EQ(journal_priority(spdlog::level::critical), 2);
  EXPECT_EQ(journal_priority(spdlog::level::err), 3);
  EXPECT_EQ(journal_priority(spdlog::level::warn), 4);
  EXPECT_EQ(journal_priority(spdlog::level::info), 6);
  EXPECT_EQ(journal_priority(spdlog::level::debug), 7);
}

}  // namespace
}  // namespace motl::daemon
