#include "yaml_reader.hpp"

#include <cmath>
#include <sstream>

namespace motl::sim::detail {

void fail(const std::string& source, const YAML::Mark& mark, const std::string& path,
          const std::string& message) {
  std::ostringstream os;
  os << source;
  if (!mark.is_null()) os << ':' << mark.line + 1 << ':' << mark.column + 1;
  os << ": " << (path.empty() ? "(top level)" : path) << ": " << message;
  throw SceneError(os.str());
}

double as_number(const YAML::Node& node, const std::string& path, const std::string& source,
                 double lo, double hi) {
  if (!node.IsScalar()) fail(source, node.Mark(), path, "expected a number");
  double v = 0.0;
  if (!YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
    fail(source, node.Mark(), path, "expected a number, got '" + node.Scalar() + "'");
  }
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "value " << v << " out of range [" << lo << ", " << hi << "]";
    fail(source, node.Mark(), path, os.str());
  }
  return v;
}

Xy as_xy(const YAML::Node& node, const std::string& path, const std::string& source) {
  if (!node.IsSequence() || node.size() != 2) {
    fail(source, node.Mark(), path, "expected a point [x, y] in metres");
  }
  return {as_number(node[0], path + "[0]", source, -1e4, 1e4),
          as_number(node[1], path + "[1]", source, -1e4, 1e4)};
}

YamlMap::YamlMap(const YAML::Node& node, std::string path, const std::string* source)
    : node_(node), path_(std::move(path)), source_(source), mark_(node.Mark()) {
  if (!node.IsMap()) fail(*source_, mark_, path_, "expected a map of keys");
}

bool YamlMap::has(const char* key) const { return static_cast<bool>(node_[key]); }

YAML::Node YamlMap::child(const char* key) {
  known_.insert(key);
  return node_[key];
}

double YamlMap::number(const char* key, double fallback, double lo, double hi) {
  const YAML::Node n = child(key);
  return n ? as_number(n, child_path(key), *source_, lo, hi) : fallback;
}

double YamlMap::required_number(const char* key, double lo, double hi) {
  const YAML::Node n = child(key);
  if (!n) fail(*source_, mark_, path_, std::string("missing required key '") + key + "'");
  return as_number(n, child_path(key), *source_, lo, hi);
}

int YamlMap::integer(const char* key, int fallback, int lo, int hi) {
  const YAML::Node n = child(key);
  if (!n) return fallback;
  const double v = as_number(n, child_path(key), *source_, lo, hi);
  if (v != std::floor(v)) fail(*source_, n.Mark(), child_path(key), "expected an integer");
  return static_cast<int>(v);
}

bool YamlMap::boolean(const char* key, bool fallback) {
  const YAML::Node n = child(key);
  if (!n) return fallback;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    fail(*source_, n.Mark(), child_path(key), "expected true or false");
  }
  return v;
}

std::string YamlMap::text(const char* key, const std::string& fallback) {
  const YAML::Node n = child(key);
  if (!n) return fallback;
  if (!n.IsScalar()) fail(*source_, n.Mark(), child_path(key), "expected a string");
  return n.Scalar();
}

Xy YamlMap::xy(const char* key) {
  const YAML::Node n = child(key);
  if (!n) fail(*source_, mark_, path_, std::string("missing required key '") + key + "'");
  return as_xy(n, child_path(key), *source_);
}

std::vector<Xy> YamlMap::xy_list(const char* key, std::size_t min_size) {
  const YAML::Node n = child(key);
  if (!n) fail(*source_, mark_, path_, std::string("missing required key '") + key + "'");
  if (!n.IsSequence() || n.size() < min_size) {
    fail(*source_, n.Mark(), child_path(key),
         "expected a list of at least " + std::to_string(min_size) + " points [x, y]");
  }
  std::vector<Xy> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.push_back(as_xy(n[i], child_path(key) + "[" + std::to_string(i) + "]", *source_));
  }
  return out;
}

Range YamlMap::range(const char* key, Range fallback, double lo, double hi) {
  const YAML::Node n = child(key);
  if (!n) return fallback;
  if (!n.IsSequence() || n.size() != 2) {
    fail(*source_, n.Mark(), child_path(key), "expected a range [low, high]");
  }
  Range r{as_number(n[0], child_path(key) + "[0]", *source_, lo, hi),
          as_number(n[1], child_path(key) + "[1]", *source_, lo, hi)};
  if (r.lo > r.hi) fail(*source_, n.Mark(), child_path(key), "low end above high end");
  return r;
}

double YamlMap::angle_deg(const char* key, double fallback_rad) {
  const YAML::Node n = child(key);
  if (!n) return fallback_rad;
  return as_number(n, child_path(key), *source_, -720.0, 720.0) * kDegToRad;
}

void YamlMap::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (known_.count(key) == 0) {
      std::string allowed;
      for (const std::string& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
      fail(*source_, it->first.Mark(), child_path(key.c_str()),
           "unknown key (expected one of: " + allowed + ")");
    }
  }
}

}  // namespace motl::sim::detail
