#pragma once
// motld's log lines. On a terminal: "2026-12-17 15:40:00.123 [info] message". Under systemd
// (JOURNAL_STREAM set: stderr is a journal stream) journald stamps each line itself and reads
// the priority from a "<N>" prefix (sd-daemon(3)), so a line is "<6>[info] message": `journalctl
// -p warning -u motld` then shows the warnings and worse.

#include <memory>

#include <spdlog/formatter.h>
#include <spdlog/common.h>

namespace motl::daemon {

// The syslog priority of a level: trace and debug 7, info 6, warn 4, error 3, critical 2.
int journal_priority(spdlog::level::level_enum level);

// The formatter of motld's lines; `journal`: with the priority prefix and without the time.
std::unique_ptr<spdlog::formatter> log_formatter(bool journal);

}  // namespace motl::daemon
