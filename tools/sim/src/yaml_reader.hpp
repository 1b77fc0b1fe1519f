#pragma once
// Strict, typed reading of a YAML map for scene files (private to the simulator). Every error
// names the file, line and column (yaml-cpp marks are 0-based; we print 1-based) and the key path,
// e.g. "atrium.yaml:12:7: people[3].plan[1].stand: expected a number, got 'ten'".

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "motl/sim/geometry.hpp"
#include "motl/sim/scene.hpp"

namespace motl::sim::detail {

[[noreturn]] void fail(const std::string& source, const YAML::Mark& mark, const std::string& path,
                       const std::string& message);

// A map node whose keys are all consumed or rejected. Owned by one parse.
class YamlMap {
 public:
  YamlMap(const YAML::Node& node, std::string path, const std::string* source);

  bool has(const char* key) const;
  YAML::Node child(const char* key);  // marks the key as known; null node when absent
  std::string child_path(const char* key) const { return path_ + (path_.empty() ? "" : ".") + key; }

  double number(const char* key, double fallback, double lo, double hi);
  double required_number(const char* key, double lo, double hi);
  int integer(const char* key, int fallback, int lo, int hi);
  bool boolean(const char* key, bool fallback);
  std::string text(const char* key, const std::string& fallback);
  Xy xy(const char* key);  // required [x, y]
  std::vector<Xy> xy_list(const char* key, std::size_t min_size);  // required
  Range range(const char* key, Range fallback, double lo, double hi);  // [lo, hi]
  // Angles are written in degrees in files (`*_deg` keys) and returned in radians.
  double angle_deg(const char* key, double fallback_rad);

  // Throws on the first key that no accessor asked for.
  void finish() const;
  const YAML::Mark& mark() const { return mark_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return *source_; }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string* source_;
  YAML::Mark mark_;
  std::set<std::string> known_;
};

double as_number(const YAML::Node& node, const std::string& path, const std::string& source,
                 double lo, double hi);
Xy as_xy(const YAML::Node& node, const std::string& path, const std::string& source);

}  // namespace motl::sim::detail
