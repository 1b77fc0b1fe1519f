// motld: the MOTL daemon. Command line -> configuration -> run_daemon().

#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "motl/daemon/config.hpp"
#include "motl/daemon/daemon.hpp"

#ifndef MOTL_VERSION
#define MOTL_VERSION "unknown"
#endif

namespace {

constexpr const char* kUsage =
    "usage: motld [--config FILE] [--set KEY=VALUE]... [--print-config] [--ready-file FILE]\n"
    "\n"
    "The MOTL daemon: receives VLP-16 data, assembles revolutions, serves GET /status.\n"
    "\n"
    "options:\n"
    "  -c, --config FILE     YAML overrides of the built-in defaults (see README.md)\n"
    "  -s, --set KEY=VALUE   override one key after the file, e.g. --set vlp16.port=2368;\n"
    "                        repeatable, VALUE is YAML (quote strings with spaces)\n"
    "      --print-config    print the effective configuration as YAML and exit\n"
    "      --check-config    validate the configuration and exit\n"
    "      --ready-file FILE once running, write pid and bound ports (key=value lines) to FILE\n"
    "  -h, --help            print this help and exit\n"
    "  -V, --version         print the version and exit\n"
    "\n"
    "Stops cleanly on SIGINT or SIGTERM. Exit status: 0 after a clean stop, 1 when a module cannot\n"
    "start, 2 for a bad command line or configuration.\n";

struct Args {
  std::optional<std::string> config;
  std::vector<std::string> overrides;
  std::optional<std::string> ready_file;
  bool print_config = false;
  bool check_config = false;
};

// Accepts "--opt VALUE" and "--opt=VALUE". Returns false with a message on a bad command line.
bool parse_args(int argc, char** argv, Args& args, bool& exit_now, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::optional<std::string> inline_value;
    if (arg.rfind("--", 0) == 0) {
      if (const std::size_t eq = arg.find('='); eq != std::string::npos) {
        inline_value = arg.substr(eq + 1);
        arg.resize(eq);
      }
    }
    auto value = [&](std::string& out) {
      if (inline_value) {
        out = *inline_value;
        return true;
      }
      if (i + 1 >= argc) {
        error = arg + " needs a value";
        return false;
      }
      out = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      exit_now = true;
      return true;
    } else if (arg == "-V" || arg == "--version") {
      std::printf("motld %s\n", MOTL_VERSION);
      exit_now = true;
      return true;
    } else if (arg == "-c" || arg == "--config") {
      if (!value(v)) return false;
      args.config = v;
    } else if (arg == "-s" || arg == "--set") {
      if (!value(v)) return false;
      args.overrides.push_back(v);
    } else if (arg == "--ready-file") {
      if (!value(v)) return false;
      args.ready_file = v;
    } else if (arg == "--print-config" && !inline_value) {
      args.print_config = true;
    } else if (arg == "--check-config" && !inline_value) {
      args.check_config = true;
    } else {
      error = "unknown option '" + std::string(argv[i]) + "'";
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  bool exit_now = false;
  std::string error;
  if (!parse_args(argc, argv, args, exit_now, error)) {
    std::fprintf(stderr, "motld: %s\n\n%s", error.c_str(), kUsage);
    return 2;
  }
  if (exit_now) return 0;

  motl::daemon::DaemonConfig config;
  try {
    config = motl::daemon::load_config(args.config, args.overrides);
  } catch (const motl::daemon::ConfigError& e) {
    std::fprintf(stderr, "motld: configuration error: %s\n", e.what());
    return 2;
  }
  if (args.print_config) {
    std::fputs(motl::daemon::to_yaml(config).c_str(), stdout);
    return 0;
  }
  if (args.check_config) {
    std::printf("motld: configuration OK\n");
    return 0;
  }
  try {
    return motl::daemon::run_daemon(config, {MOTL_VERSION, args.ready_file, args.config, args.overrides});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motld: fatal: %s\n", e.what());
    return 1;
  }
}
