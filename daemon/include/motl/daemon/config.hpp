#pragma once
// motld's configuration: one typed options struct per component, defaults in code. YAML (a file
// plus `--set KEY=VALUE` overrides) is parsed and validated once, here, at the edge; everything
// downstream receives these structs. README.md documents every key.
//
// Pure functions over values: thread-compatible.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace motl::daemon {

struct Vlp16Config {
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 2368;           // data packets; 0 = an ephemeral port (tests)
  std::uint16_t position_port = 8308;  // position packets; 0 = do not listen
  std::string multicast_group;         // joined on both sockets when set
  std::string sender;                  // accept only this sender IPv4 address when set
  std::int64_t rcvbuf_bytes = 4 * 1024 * 1024;  // requested SO_RCVBUF, capped by net.core.rmem_max
  std::uint32_t queue_capacity = 4096;          // packets between receiver and assembly (≈5 s)
  double cut_azimuth_deg = 180.0;               // where one revolution ends and the next begins
};

struct StatusConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 9468;  // HTTP GET /status; 0 = pick a free port and log it
  double log_interval_s = 5.0;  // one statistics line per interval
};

struct LogConfig {
  std::string level = "info";  // trace, debug, info, warn, error, critical, off
};

struct DaemonConfig {
  Vlp16Config vlp16;
  StatusConfig status;
  LogConfig log;
  std::string state_dir = "/var/lib/motl";  // learned models and samples (next issues)
};

// A configuration that cannot be used. what() names the source ("FILE:LINE:COL" or
// "--set KEY=VALUE"), the key path and what is wrong, ready to print as is.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads defaults, then the YAML file (when given), then applies each "KEY.PATH=VALUE" override
// onto the YAML tree, then validates. Throws ConfigError.
DaemonConfig load_config(const std::optional<std::string>& path, const std::vector<std::string>& overrides);

// Same, from YAML text; `source_name` stands in for the file name in messages.
DaemonConfig parse_config(const std::string& yaml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides = {});

// The effective configuration as YAML that parse_config() accepts (for --print-config).
std::string to_yaml(const DaemonConfig& config);

// Every key path, e.g. "vlp16.port", in schema order.
std::vector<std::string> config_keys();

}  // namespace motl::daemon
