#include "motl/daemon/leg_model_file.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "motl/core/upper_body_detector.hpp"

namespace motl::daemon {

namespace {

// The installed copy when there is one, else the source tree's (a build tree).
std::string shipped_path(const char* installed_dir, const char* source_dir, const char* name) {
  namespace fs = std::filesystem;
  for (const char* dir : {installed_dir, source_dir}) {
    const fs::path p = fs::path(dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return (fs::path(installed_dir) / name).string();
}

// `what` names the file in errors ("leg model"); `key_hint` says how to get one.
template <typename Decode>
auto load_checked(const std::string& file, const char* what, const char* key_hint, Decode decode) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error(std::string(what) + " " + file + ": no such file (" + key_hint + ")");
  std::ifstream in(file, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.eof() && in.fail()) throw std::runtime_error(std::string(what) + " " + file + ": read failed");
  try {
    return decode(bytes);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(what) + " " + file + ": " + e.what());
  }
}

}  // namespace

std::string default_leg_model_path() {
  return shipped_path(MOTL_INSTALLED_LEGS_DIR, MOTL_SOURCE_LEGS_DIR, "utm30lx.model");
}

std::shared_ptr<const LegForest> load_leg_model(const std::string& path) {
  return load_checked(path.empty() ? default_leg_model_path() : path, "leg model",
                      "legs.model; `motl train-legs` makes one", [](const std::vector<std::uint8_t>& bytes) {
                        return std::make_shared<const LegForest>(deserialize_leg_forest(bytes));
                      });
}

std::string default_upper_body_template_path() {
  return shipped_path(MOTL_INSTALLED_UPPER_BODY_DIR, MOTL_SOURCE_UPPER_BODY_DIR, "xtion.template");
}

std::shared_ptr<const UpperBodyTemplate> load_upper_body_template(const std::string& path) {
  return load_checked(path.empty() ? default_upper_body_template_path() : path, "upper-body template",
                      "upper_body.template_file; `motl train-upper-body` makes one",
                      [](const std::vector<std::uint8_t>& bytes) {
                        return std::make_shared<const UpperBodyTemplate>(decode_upper_body_template(bytes));
                      });
}

StaticDetectorFiles load_static_detector_files(const PerceptionOptions& options, bool hokuyo_enabled,
                                               bool xtion_enabled) {
  StaticDetectorFiles files;
  const LabelMode mode = options.tracking.labels.mode;
  if (hokuyo_enabled) {
    try {
      files.legs = load_leg_model(options.leg_model_path);
    } catch (const std::runtime_error& e) {
      if (uses_detector(mode, DetectorId::kLegs2d)) throw;
      files.warnings.push_back(std::string("hokuyo: ") + e.what() + "; no leg detection (labels.mode " +
                               to_string(mode) + " does not use it)");
    }
  }
  if (xtion_enabled) {
    try {
      files.upper_body = load_upper_body_template(options.upper_body_template_path);
      UpperBodyDetector check(files.upper_body, options.xtion_mount, options.upper_body);  // options valid
    } catch (const std::exception& e) {
      if (uses_detector(mode, DetectorId::kUpperBodyRgbd)) throw std::runtime_error(std::string("xtion: ") + e.what());
      files.upper_body.reset();
      files.warnings.push_back(std::string("xtion: ") + e.what() + "; no upper-body detection (labels.mode " +
                               to_string(mode) + " does not use it)");
    }
  }
  return files;
}

}  // namespace motl::daemon
