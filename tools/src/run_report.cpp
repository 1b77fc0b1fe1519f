#include "run_report.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "scene_mount.hpp"

namespace motl::tools {

std::optional<daemon::DaemonConfig> command_config(const char* command, const std::optional<std::string>& file,
                                                   const std::vector<std::string>& overrides) {
  try {
    return daemon::load_config(file, overrides);
  } catch (const daemon::ConfigError& e) {
    std::fprintf(stderr, "motl %s: configuration error: %s\n", command, e.what());
    return std::nullopt;
  }
}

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

bool use_recording_mount(const std::string& recording_dir, const daemon::DaemonConfig& config,
                         daemon::PerceptionOptions& options) {
  const daemon::DetectionConfig defaults;
  const daemon::DetectionConfig& d = config.detection;
  const bool default_pose = d.sensor_x_m == defaults.sensor_x_m && d.sensor_y_m == defaults.sensor_y_m &&
                            d.sensor_z_m == defaults.sensor_z_m && d.sensor_roll_deg == defaults.sensor_roll_deg &&
                            d.sensor_pitch_deg == defaults.sensor_pitch_deg &&
                            d.sensor_yaw_deg == defaults.sensor_yaw_deg;
  const daemon::HokuyoConfig hokuyo_defaults;
  const daemon::HokuyoConfig& h = config.hokuyo;
  const bool default_hokuyo = h.mount_x_m == hokuyo_defaults.mount_x_m && h.mount_y_m == hokuyo_defaults.mount_y_m &&
                              h.mount_z_m == hokuyo_defaults.mount_z_m &&
                              h.mount_yaw_deg == hokuyo_defaults.mount_yaw_deg;
  bool used = false;
  if (default_hokuyo) {
    if (const std::optional<LaserMount> laser = recording_hokuyo_mount(recording_dir)) {
      options.hokuyo_mount = *laser;
      used = true;
    }
  }
  const daemon::XtionConfig xtion_defaults;
  const daemon::XtionConfig& x = config.xtion;
  const bool default_xtion = x.mount_x_m == xtion_defaults.mount_x_m && x.mount_y_m == xtion_defaults.mount_y_m &&
                             x.mount_z_m == xtion_defaults.mount_z_m &&
                             x.mount_pitch_deg == xtion_defaults.mount_pitch_deg &&
                             x.mount_yaw_deg == xtion_defaults.mount_yaw_deg;
  if (default_xtion) {
    if (const std::optional<CameraMount> camera = recording_xtion_mount(recording_dir)) {
      options.xtion_mount = *camera;
      used = true;
    }
  }
  if (!default_pose) return used;
  const std::optional<Eigen::Isometry3f> mount = recording_mount(recording_dir);
  if (!mount) return used;
  daemon::set_vlp16_mount(options, *mount);
  return true;
}

void write_file_atomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

std::string iterations_csv(const OfflineRunResult& result) {
  std::string s = "iteration,positives,negatives,wrong_positives,wrong_negatives,stability,recording_s\n";
  for (const IterationRecord& r : result.iterations) {
    char line[256];
    std::snprintf(line, sizeof line, "%u,%zu,%zu,%zu,%zu,%.6f,%.1f\n", r.iteration, r.positives, r.negatives,
                  r.wrong_positives, r.wrong_negatives, r.stability, r.recording_s);
    s += line;
  }
  return s;
}

std::string timing_csv(const OfflineRunResult& result) {
  std::string s = "iteration,samples,training_s\n";
  for (const IterationRecord& r : result.iterations) {
    char line[96];
    std::snprintf(line, sizeof line, "%u,%zu,%.3f\n", r.iteration, r.positives + r.negatives, r.training_s);
    s += line;
  }
  return s;
}

}  // namespace motl::tools
