// motld: the MOTL daemon. Command line -> configuration -> run_daemon().

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "motl/daemon/config.hpp"
#include "motl/daemon/daemon.hpp"
#include "motl/daemon/leg_model_file.hpp"
#include "motl/daemon/perception_config.hpp"
#include "motl/daemon/test_hooks.hpp"

#ifndef MOTL_VERSION
#define MOTL_VERSION "unknown"
#endif

namespace {

constexpr const char* kDescription =
    "The MOTL daemon: receives the sensors' data, tracks people, labels and learns, serves GET /status.";

constexpr const char* kFooter =
    "Stops cleanly on SIGINT or SIGTERM. Exit status: 0 after a clean stop, 1 when a module cannot\n"
    "start, 2 for a bad command line or configuration.";

struct Args {
  std::optional<std::string> config;
  std::vector<std::string> overrides;
  std::optional<std::string> ready_file;
  bool print_config = false;
  bool check_config = false;
};

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app(kDescription, "motld");
  app.footer(kFooter);
  app.set_version_flag("-V,--version", "motld " MOTL_VERSION, "print the version and exit");
  std::string config_file, ready_file;
  CLI::Option* config_option =
      app.add_option("-c,--config", config_file, "YAML overrides of the built-in defaults (README \"Configuration keys\")")
          ->type_name("FILE");
  app.add_option("-s,--set", args.overrides,
                 "override one key after the file, e.g. --set vlp16.port=2368; repeatable, VALUE is YAML "
                 "(quote strings with spaces)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_flag("--print-config", args.print_config, "print the effective configuration as YAML and exit");
  app.add_flag("--check-config", args.check_config, "validate the configuration and exit");
  CLI::Option* ready_option =
      app.add_option("--ready-file", ready_file, "once running, write pid and bound ports (key=value lines) to FILE")
          ->type_name("FILE");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (config_option->count() > 0) args.config = config_file;
  if (ready_option->count() > 0) args.ready_file = ready_file;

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
    // And the files startup loads with it: the leg model and the upper-body template.
    try {
      const auto files = motl::daemon::load_static_detector_files(motl::daemon::perception_options(config),
                                                                  config.hokuyo.enabled, config.xtion.enabled);
      for (const std::string& w : files.warnings) std::fprintf(stderr, "motld: warning: %s\n", w.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "motld: configuration error: %s\n", e.what());
      return 2;
    }
    std::printf("motld: configuration OK\n");
    return 0;
  }
  // Test hooks (README "Tests"), from the environment, before any thread starts.
  if (const char* stall = std::getenv("MOTL_TEST_STALL")) motl::daemon::set_test_stall(stall);
  try {
    return motl::daemon::run_daemon(config, {MOTL_VERSION, args.ready_file, args.config, args.overrides});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motld: fatal: %s\n", e.what());
    return 1;
  }
}
