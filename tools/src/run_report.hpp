#pragma once
// Shared by `motl run` and `motl eval`: the configuration flags both take, and the per-iteration
// table of an offline run.

#include <optional>
#include <string>
#include <vector>

#include "motl/daemon/config.hpp"
#include "offline_run.hpp"

namespace motl::tools {

// --config FILE and --set KEY=VALUE, collected while parsing a command line.
struct ConfigArgs {
  std::optional<std::string> file;
  std::vector<std::string> overrides;
  // Consumes argv[i] (and its value) when it is one of the two flags; false otherwise.
  bool take(int argc, char** argv, int& i);
};

// The configuration a command runs with (defaults, FILE, the --set overrides); on a bad one,
// prints "motl COMMAND: configuration error: ..." and returns nothing (the command exits 2).
std::optional<daemon::DaemonConfig> command_config(const char* command, const std::optional<std::string>& file,
                                                   const std::vector<std::string>& overrides);

// Recordings of the simulator carry their scene: unless the configuration moves a sensor from
// its built-in default pose (detection.sensor_*, hokuyo.mount_*), the scene's mount of that
// sensor is used. Returns true when it did so for either.
bool use_recording_mount(const std::string& recording_dir, const daemon::DaemonConfig& config,
                         daemon::PerceptionOptions& options);

// iteration,positives,negatives,wrong_positives,wrong_negatives,stability,recording_s: the same
// for every deterministic run of the same recording.
// Writes `bytes` to PATH.tmp, then renames it to `path`: a reader never sees half a file.
// Throws std::runtime_error (or std::filesystem::filesystem_error) naming the file.
void write_file_atomically(const std::string& path, const std::vector<std::uint8_t>& bytes);

std::string iterations_csv(const OfflineRunResult& result);
// iteration,samples,training_s: wall-clock training time, which of course varies.
std::string timing_csv(const OfflineRunResult& result);

}  // namespace motl::tools
