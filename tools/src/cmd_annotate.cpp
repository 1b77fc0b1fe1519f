// `motl annotate export|truth`: frames to annotate by hand (each revolution as a PCD file and a
// draft annotations.jsonl whose candidate boxes are the pipeline's human-sized clusters), and
// annotations from a simulated recording's truth (what a perfect annotator would draw).

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "bag_recording.hpp"
#include "cli_exit.hpp"
#include "commands.hpp"
#include "evaluation.hpp"
#include "run_report.hpp"
#include "motl/daemon/config.hpp"
#include "motl/daemon/perception_config.hpp"

namespace motl::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDescription =
    "Annotated frames for `motl eval --test-annotations` (README \"Evaluation on annotated frames\"; the format is\n"
    "annotations.jsonl in tools/sim/FORMATS.md).\n"
    "  export: FRAMES revolutions of a recording or bag, evenly spread, as OUT/frames/STAMP.pcd (x y z intensity,\n"
    "          sensor frame: pcl_viewer, CloudCompare) and OUT/annotations.jsonl, one line a frame with the\n"
    "          pipeline's human-sized clusters as \"candidate\" boxes. Review every box: set its category to\n"
    "          pedestrian, group or dont_care, correct min/max, delete what is not a person, add the people\n"
    "          the pipeline missed. Evaluation refuses a file that still holds a candidate.\n"
    "  import-lcas: the labels the L-CAS annotation tool writes beside the exported frames (STAMP.txt) as\n"
    "          annotations.jsonl.\n"
    "  truth:  the same frames of a simulated recording annotated from its ground truth.";

void write_pcd(const fs::path& path, const Revolution& r) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot create");
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
         "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
      << r.points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << r.points.size() << "\nDATA ascii\n";
  char line[96];
  for (const LidarPoint& p : r.points) {
    std::snprintf(line, sizeof line, "%.4f %.4f %.4f %u\n", static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                  static_cast<double>(p.z_m), static_cast<unsigned>(p.intensity));
    out << line;
  }
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace

int cmd_annotate(int argc, char** argv) {
  CLI::App app(kDescription, "motl annotate");
  app.require_subcommand(1);
  std::string recording, bag, out;
  std::size_t frames = 100;
  std::uint32_t min_points = 10;
  std::optional<std::string> config_file;
  std::vector<std::string> overrides;
  bool quiet = false;
  BagTopicOptions topic_options;

  CLI::App* export_cmd = app.add_subcommand("export", "frames to annotate and a draft annotations.jsonl");
  CLI::Option* recording_option =
      export_cmd->add_option("--recording", recording, "recording directory")->check(CLI::ExistingDirectory);
  CLI::Option* bag_option = export_cmd->add_option("--bag", bag, "a ROS1 bag (imported into OUT/recording)")
                                ->check(CLI::ExistingFile)
                                ->excludes(recording_option);
  topic_options.add(*export_cmd, bag_option);
  export_cmd->add_option("--out", out, "directory for frames/ and annotations.jsonl")->required();
  export_cmd->add_option("--frames", frames, "revolutions, evenly spread (the paper annotated 100)")->capture_default_str();
  export_cmd->add_option("--config", config_file, "motld configuration (its 3D detection makes the candidates)")
      ->check(CLI::ExistingFile);
  export_cmd->add_option("--set", overrides, "override one configuration key (repeatable)");
  export_cmd->add_flag("--quiet", quiet, "no progress on stderr");

  CLI::App* truth_cmd = app.add_subcommand("truth", "annotations of a simulated recording from its ground truth");
  std::string truth_recording, truth_out;
  truth_cmd->add_option("--recording", truth_recording, "a `motl sim` recording")
      ->required()
      ->check(CLI::ExistingDirectory);
  truth_cmd->add_option("--out", truth_out, "annotations.jsonl to write")->required();
  truth_cmd->add_option("--frames", frames, "revolutions, evenly spread")->capture_default_str();
  truth_cmd->add_option("--min-person-points", min_points, "people with fewer returns are dont_care")
      ->capture_default_str();

  CLI::App* lcas_cmd = app.add_subcommand(
      "import-lcas", "annotations.jsonl from the L-CAS annotation tool's labels (one STAMP.txt beside each exported "
                     "STAMP.pcd: category cx cy cz minx miny minz maxx maxy maxz visibility, sensor frame)");
  std::string lcas_dir, lcas_out;
  lcas_cmd->add_option("dir", lcas_dir, "the export's frames/ directory, with the label files")
      ->required()
      ->check(CLI::ExistingDirectory);
  lcas_cmd->add_option("--out", lcas_out, "annotations.jsonl to write")->required();

  try {
    app.parse(argc, argv);
    if (export_cmd->parsed() && recording.empty() && bag.empty()) throw CLI::RequiredError("--recording or --bag");
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  if (lcas_cmd->parsed()) {
    std::size_t unlabelled = 0;
    const Annotations a = read_lcas_labels(lcas_dir, &unlabelled);
    std::string text;
    std::size_t boxes = 0;
    for (const AnnotatedFrame& f : a.frames) {
      text += annotation_line(f);
      boxes += f.boxes.size();
    }
    write_file_atomically(lcas_out, std::vector<std::uint8_t>(text.begin(), text.end()));
    std::printf("%s: %zu frames, %zu boxes from %s (%zu frames without labels left out)\n", lcas_out.c_str(),
                a.frames.size(), boxes, lcas_dir.c_str(), unlabelled);
    return 0;
  }
  if (truth_cmd->parsed()) {
    const Annotations a = truth_annotations(truth_recording, frames, min_points);
    std::string text;
    std::size_t boxes = 0;
    for (const AnnotatedFrame& f : a.frames) {
      text += annotation_line(f);
      boxes += f.boxes.size();
    }
    write_file_atomically(truth_out, std::vector<std::uint8_t>(text.begin(), text.end()));
    std::printf("%s: %zu frames, %zu boxes from the truth of %s\n", truth_out.c_str(), a.frames.size(), boxes,
                truth_recording.c_str());
    return 0;
  }

  const std::optional<daemon::DaemonConfig> loaded = command_config("annotate", config_file, overrides);
  if (!loaded) return 2;
  const daemon::DaemonConfig& config = *loaded;
  fs::create_directories(fs::path(out) / "frames");
  if (!bag.empty()) {
    const BagTopics topics = topic_options.topics(config.bag);
    recording = (fs::path(out) / "recording").string();
    const BagImport imported = import_bag(bag, recording, topics, quiet);
    if (!quiet) std::fprintf(stderr, "motl annotate: %s\n", describe(imported, bag, topics, recording).c_str());
  }
  daemon::PerceptionOptions perception = daemon::perception_options(config);
  use_recording_mount(recording, config, perception);
  const fs::path annotations = fs::path(out) / "annotations.jsonl";
  std::string text;
  std::size_t written = 0, candidates = 0;
  draft_annotations(recording, perception.detection, frames, [&](const AnnotationDraft& d) {
    write_pcd(fs::path(out) / "frames" / (std::to_string(d.frame.stamp_ns) + ".pcd"), d.revolution);
    text += annotation_line(d.frame);
    candidates += d.frame.boxes.size();
    if (++written % 10 == 0 && !quiet) std::fprintf(stderr, "\rmotl annotate: %zu frames", written);
  });
  if (!quiet && written >= 10) std::fprintf(stderr, "\n");
  write_file_atomically(annotations.string(), std::vector<std::uint8_t>(text.begin(), text.end()));
  std::printf("%s: %zu frames (%s/frames/STAMP.pcd), %zu candidate boxes to review\n", annotations.c_str(), written,
              out.c_str(), candidates);
  return 0;
}

}  // namespace motl::tools
