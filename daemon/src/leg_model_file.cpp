#include "motl/daemon/leg_model_file.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace motl::daemon {

std::string default_leg_model_path() {
  namespace fs = std::filesystem;
  for (const char* dir : {MOTL_INSTALLED_LEGS_DIR, MOTL_SOURCE_LEGS_DIR}) {
    const fs::path p = fs::path(dir) / "utm30lx.model";
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return (std::filesystem::path(MOTL_INSTALLED_LEGS_DIR) / "utm30lx.model").string();
}

std::shared_ptr<const LegForest> load_leg_model(const std::string& path) {
  const std::string file = path.empty() ? default_leg_model_path() : path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error("leg model " + file + ": no such file (legs.model; `motl train-legs` makes one)");
  std::ifstream in(file, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.eof() && in.fail()) throw std::runtime_error("leg model " + file + ": read failed");
  try {
    return std::make_shared<const LegForest>(deserialize_leg_forest(bytes));
  } catch (const std::exception& e) {
    throw std::runtime_error("leg model " + file + ": " + e.what());
  }
}

}  // namespace motl::daemon
