#include "run_report.hpp"

#include <cstdio>
#include <stdexcept>

namespace motl::tools {

bool ConfigArgs::take(int argc, char** argv, int& i) {
  const std::string arg = argv[i];
  if (arg != "--config" && arg != "--set") return false;
  if (i + 1 >= argc) throw std::invalid_argument("missing value after '" + arg + "'");
  const std::string value = argv[++i];
  if (arg == "--config") {
    file = value;
  } else {
    overrides.push_back(value);
  }
  return true;
}

std::string iterations_csv(const OfflineRunResult& result) {
  std::string s = "iteration,positives,negatives,wrong_positives,wrong_negatives,stability,training_s,recording_s\n";
  for (const IterationRecord& r : result.iterations) {
    char line[256];
    std::snprintf(line, sizeof line, "%u,%zu,%zu,%zu,%zu,%.6f,%.3f,%.1f\n", r.iteration, r.positives, r.negatives,
                  r.wrong_positives, r.wrong_negatives, r.stability, r.training_s, r.recording_s);
    s += line;
  }
  return s;
}

}  // namespace motl::tools
