#include "annotations.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace motl::tools {

namespace {

using nlohmann::json;

constexpr const char* kCategories[] = {"pedestrian", "group", "dont_care", "candidate"};

Eigen::Vector3f vector3(const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) throw std::invalid_argument(std::string(key) + " is not [x, y, z]");
  Eigen::Vector3f out;
  for (int i = 0; i < 3; ++i) {
    if (!v[static_cast<std::size_t>(i)].is_number()) throw std::invalid_argument(std::string(key) + " is not [x, y, z]");
    out[i] = v[static_cast<std::size_t>(i)].get<float>();
    if (!std::isfinite(out[i])) throw std::invalid_argument(std::string(key) + " is not finite");
  }
  return out;
}

void only_keys(const json& j, std::initializer_list<const char*> keys, const std::string& where) {
  for (const auto& [key, value] : j.items()) {
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; }))
      throw std::invalid_argument("unknown key " + where + key);
  }
}

}  // namespace

const char* to_string(AnnotationCategory c) { return kCategories[static_cast<int>(c)]; }

Annotations read_annotations(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Annotations a;
  a.path = path;
  std::string text;
  for (std::uint64_t line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos || text[text.find_first_not_of(" \t")] == '#') continue;
    try {
      const json j = json::parse(text);
      if (!j.is_object()) throw std::invalid_argument("not a JSON object");
      only_keys(j, {"stamp_ns", "frame", "boxes"}, "");
      AnnotatedFrame f;
      f.line = line;
      const json& stamp = j.at("stamp_ns");
      if (!stamp.is_number_integer() || stamp.get<std::int64_t>() <= 0)
        throw std::invalid_argument("stamp_ns is not a positive integer (ns since 1970)");
      f.stamp_ns = stamp.get<std::int64_t>();
      const std::string frame = j.value("frame", std::string("sensor"));
      if (frame != "sensor" && frame != "base_link")
        throw std::invalid_argument("frame '" + frame + "' (sensor or base_link)");
      f.base_link = frame == "base_link";
      if (!j.at("boxes").is_array()) throw std::invalid_argument("boxes is not an array");
      std::size_t index = 0;
      for (const json& b : j.at("boxes")) {
        const std::string where = "boxes[" + std::to_string(index++) + "].";
        if (!b.is_object()) throw std::invalid_argument(where + " is not an object");
        only_keys(b, {"category", "min", "max", "visibility"}, where);
        AnnotatedBox box;
        const std::string category = b.at("category").get<std::string>();
        const auto* found = std::find(std::begin(kCategories), std::end(kCategories), category);
        if (found == std::end(kCategories))
          throw std::invalid_argument(where + "category '" + category + "' (pedestrian, group, dont_care or candidate)");
        box.category = static_cast<AnnotationCategory>(found - std::begin(kCategories));
        box.box.min_m = vector3(b, "min");
        box.box.max_m = vector3(b, "max");
        if (!(box.box.min_m.array() < box.box.max_m.array()).all())
          throw std::invalid_argument(where + "min is not below max on every axis");
        const std::string visibility = b.value("visibility", std::string("visible"));
        if (visibility != "visible" && visibility != "partial")
          throw std::invalid_argument(where + "visibility '" + visibility + "' (visible or partial)");
        box.partial = visibility == "partial";
        f.boxes.push_back(box);
      }
      if (!a.frames.empty() && f.stamp_ns <= a.frames.back().stamp_ns)
        throw std::invalid_argument("stamp_ns " + std::to_string(f.stamp_ns) + " is not after the frame of line " +
                                    std::to_string(a.frames.back().line));
      a.frames.push_back(std::move(f));
    } catch (const std::exception& e) {
      // nlohmann's own words for JSON errors and missing keys ("key 'max' not found").
      throw std::runtime_error(path + ":" + std::to_string(line) + ": " + e.what());
    }
  }
  if (a.frames.empty()) throw std::runtime_error(path + ": no annotated frames");
  return a;
}

Annotations read_lcas_labels(const std::string& dir, std::size_t* frames_without_labels) {
  namespace fs = std::filesystem;
  Annotations a;
  a.path = dir;
  std::size_t unlabelled = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": not a directory");
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const fs::path& p = e.path();
    const std::string stem = p.stem().string();
    if (stem.empty() || stem.find_first_not_of("0123456789") != std::string::npos) continue;  // not STAMP.*
    if (p.extension() == ".pcd") {
      unlabelled += !fs::exists(fs::path(p).replace_extension(".txt"));
      continue;
    }
    if (p.extension() != ".txt") continue;
    AnnotatedFrame f;
    f.stamp_ns = static_cast<TimeNs>(std::stoll(stem));
    f.line = 0;
    std::ifstream in(p);
    if (!in) throw std::runtime_error(p.string() + ": cannot open");
    std::string text;
    for (std::uint64_t line = 1; std::getline(in, text); ++line) {
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream fields(text);
      std::string category;
      double v[10];
      fields >> category;
      for (double& x : v) fields >> x;
      std::string extra;
      if (!fields || (fields >> extra))
        throw std::runtime_error(p.string() + ":" + std::to_string(line) +
                                 ": expected 11 fields: category cx cy cz minx miny minz maxx maxy maxz visibility");
      AnnotatedBox box;
      box.category = category == "pedestrian" ? AnnotationCategory::kPedestrian
                     : category == "group"    ? AnnotationCategory::kGroup
                                              : AnnotationCategory::kDontCare;
      box.box.min_m = Eigen::Vector3f(static_cast<float>(v[3]), static_cast<float>(v[4]), static_cast<float>(v[5]));
      box.box.max_m = Eigen::Vector3f(static_cast<float>(v[6]), static_cast<float>(v[7]), static_cast<float>(v[8]));
      if (!box.box.min_m.allFinite() || !box.box.max_m.allFinite() || !(box.box.min_m.array() < box.box.max_m.array()).all())
        throw std::runtime_error(p.string() + ":" + std::to_string(line) + ": min is not below max on every axis");
      if (v[9] != 0.0 && v[9] != 1.0)
        throw std::runtime_error(p.string() + ":" + std::to_string(line) + ": visibility " + std::to_string(v[9]) +
                                 " (0 visible, 1 partially)");
      box.partial = v[9] == 1.0;
      f.boxes.push_back(box);
    }
    a.frames.push_back(std::move(f));
  }
  std::sort(a.frames.begin(), a.frames.end(),
            [](const AnnotatedFrame& x, const AnnotatedFrame& y) { return x.stamp_ns < y.stamp_ns; });
  for (std::size_t i = 0; i < a.frames.size(); ++i) a.frames[i].line = i + 1;
  if (frames_without_labels != nullptr) *frames_without_labels = unlabelled;
  if (a.frames.empty()) throw std::runtime_error(dir + ": no STAMP.txt label files");
  return a;
}

std::string annotation_line(const AnnotatedFrame& f) {
  json boxes = json::array();
  // Each float at its shortest decimal that reads back as the same float: a box written around
  // points holds exactly them when read back.
  const auto exact = [](float v) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, v).ptr;
    return std::strtod(std::string(text, end).c_str(), nullptr);
  };
  const auto point = [&](const Eigen::Vector3f& p) { return json::array({exact(p.x()), exact(p.y()), exact(p.z())}); };
  for (const AnnotatedBox& b : f.boxes) {
    boxes.push_back({{"category", to_string(b.category)},
                     {"min", point(b.box.min_m)},
                     {"max", point(b.box.max_m)},
                     {"visibility", b.partial ? "partial" : "visible"}});
  }
  json j = {{"stamp_ns", f.stamp_ns}, {"frame", f.base_link ? "base_link" : "sensor"}, {"boxes", boxes}};
  return j.dump() + "\n";
}

Box3 sensor_box(const AnnotatedFrame& frame, const AnnotatedBox& box, const Eigen::Isometry3f& sensor_to_robot) {
  if (!frame.base_link) return box.box;
  const Eigen::Isometry3f robot_to_sensor = sensor_to_robot.inverse();
  Box3 out;
  out.min_m = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  out.max_m = Eigen::Vector3f::Constant(-std::numeric_limits<float>::max());
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3f p((corner & 1) ? box.box.max_m.x() : box.box.min_m.x(),
                            (corner & 2) ? box.box.max_m.y() : box.box.min_m.y(),
                            (corner & 4) ? box.box.max_m.z() : box.box.min_m.z());
    const Eigen::Vector3f s = robot_to_sensor * p;
    out.min_m = out.min_m.cwiseMin(s);
    out.max_m = out.max_m.cwiseMax(s);
  }
  return out;
}

const AnnotatedFrame* find_frame(const Annotations& a, TimeNs end_ns, TimeNs tolerance_ns) {
  const auto it = std::lower_bound(a.frames.begin(), a.frames.end(), end_ns - tolerance_ns,
                                   [](const AnnotatedFrame& f, TimeNs t) { return f.stamp_ns < t; });
  if (it == a.frames.end() || it->stamp_ns > end_ns + tolerance_ns) return nullptr;
  return &*it;
}

}  // namespace motl::tools
