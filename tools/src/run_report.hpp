#pragma once
// Shared by `motl run` and `motl eval`: the configuration flags both take, and the per-iteration
// table of an offline run.

#include <optional>
#include <string>
#include <vector>

#include "offline_run.hpp"

namespace motl::tools {

// --config FILE and --set KEY=VALUE, collected while parsing a command line.
struct ConfigArgs {
  std::optional<std::string> file;
  std::vector<std::string> overrides;
  // Consumes argv[i] (and its value) when it is one of the two flags; false otherwise.
  bool take(int argc, char** argv, int& i);
};

// iteration,positives,negatives,wrong_positives,wrong_negatives,stability,training_s,recording_s
std::string iterations_csv(const OfflineRunResult& result);

}  // namespace motl::tools
