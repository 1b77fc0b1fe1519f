// `motl train-upper-body --scene FILE --seed N... --out FILE`: builds the RGB-D upper-body
// detector's head-and-shoulders template from labelled simulated depth and reports how the
// detector does with it on held-out frames.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_exit.hpp"
#include "commands.hpp"
#include "run_report.hpp"
#include "depth_frames.hpp"
#include "upper_body_evaluation.hpp"
#include "motl/core/upper_body_detector.hpp"
#include "motl/core/upper_body_template.hpp"

namespace motl::tools {
namespace {

constexpr const char* kDescription =
    "Builds the RGB-D upper-body detector's depth template (Jafari et al. 2014, the STRANDS\n"
    "upper_body_detector) from simulated Xtion frames rendered in memory: every region the\n"
    "detector's free-space step accepts that holds exactly one person whose head and shoulders\n"
    "are in view is cropped exactly as the detector crops it, and the crops are averaged.\n"
    "Then runs the detector with the new template on held-out frames (--test-scene, --test-seed)\n"
    "and prints its precision and recall of people (a detection within 0.4 m of a head; recall\n"
    "over the people the simulator marks detectable), by range and posture. The same arguments\n"
    "give the same file, byte for byte. Progress goes to stderr.";

struct Args {
  std::string scene;
  std::vector<std::uint64_t> seeds;
  double seconds = 120.0;
  std::uint32_t every = 15;  // 2 frames a second: consecutive frames are alike
  int size = kDefaultUpperBodyTemplateSize;
  std::string test_scene;
  std::uint64_t test_seed = 0;
  double test_seconds = 60.0;
  std::uint32_t test_every = 3;
  std::vector<std::string> test_recordings;
  std::string out;
  bool quiet = false;
};

void progress(bool quiet, const char* what, std::uint64_t seed, std::uint64_t frames, const std::string& extra) {
  if (quiet) return;
  std::fprintf(stderr, "\r%s seed %llu: %llu frames%s   ", what, static_cast<unsigned long long>(seed),
               static_cast<unsigned long long>(frames), extra.c_str());
}

}  // namespace

int cmd_train_upper_body(int argc, char** argv) {
  Args a;
  CLI::App app(kDescription, "motl train-upper-body");
  app.add_option("--scene", a.scene, "scene file to render the training frames from")->required()->check(CLI::ExistingFile);
  app.add_option("--seed", a.seeds, "a training seed (repeatable)")->required();
  app.add_option("--seconds", a.seconds, "simulated seconds per training seed")->check(CLI::Range(1.0, 36000.0))
      ->capture_default_str();
  app.add_option("--every", a.every, "use every N-th frame of 30 a second")->check(CLI::Range(1, 3000))
      ->capture_default_str();
  app.add_option("--size", a.size, "template size in pixels")
      ->check(CLI::Range(kMinUpperBodyTemplateSize, kMaxUpperBodyTemplateSize))->capture_default_str();
  app.add_option("--test-scene", a.test_scene, "held-out scene (default: --scene)")->check(CLI::ExistingFile);
  app.add_option("--test-seed", a.test_seed, "held-out seed (none: no test)");
  app.add_option("--test-seconds", a.test_seconds, "held-out simulated seconds")->check(CLI::Range(1.0, 36000.0))
      ->capture_default_str();
  app.add_option("--test-every", a.test_every, "score every N-th held-out frame")->check(CLI::Range(1, 3000))
      ->capture_default_str();
  app.add_option("--test-recording", a.test_recordings,
                 "a held-out recording made with motl sim --xtion (repeatable): its xtion.oni read through "
                 "OpenNI2, scored against its truth.jsonl")
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", a.out, "template file to write (through FILE.tmp and a rename)")->required();
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  if (a.test_scene.empty()) a.test_scene = a.scene;
  // Before minutes of rendering: the output must be writable.
  {
    std::ofstream probe(a.out + ".tmp", std::ios::binary | std::ios::trunc);
    if (!probe) {
      std::fprintf(stderr, "motl train-upper-body: cannot write %s.tmp (--out)\n", a.out.c_str());
      return 1;
    }
    probe.close();
    std::remove((a.out + ".tmp").c_str());
  }
  try {
    std::vector<TemplateExample> examples;
    UpperBodyScoring scoring;
    std::vector<UpperBodyRoi> rois;
    std::uint64_t training_frames = 0;
    for (const std::uint64_t seed : a.seeds) {
      std::unique_ptr<LabelledDepthSource> source = render_xtion_scene(a.scene, seed, a.seconds, a.every);
      UpperBodyRoiFinder finder(camera_mount(source->spec()), UpperBodyRoiOptions{});
      LabelledDepthFrame frame;
      std::uint64_t frames = 0;
      while (source->next(frame)) {
        collect_template_examples(frame, finder, rois, scoring, examples);
        if (++frames % 20 == 0) progress(a.quiet, "training", seed, frames, ", " + std::to_string(examples.size()) + " examples");
      }
      progress(a.quiet, "training", seed, frames, ", " + std::to_string(examples.size()) + " examples");
      training_frames += frames;
    }
    if (!a.quiet) std::fputc('\n', stderr);
    auto tmpl = std::make_shared<UpperBodyTemplate>(build_upper_body_template(examples, a.size));
    const std::vector<std::uint8_t> bytes = encode_upper_body_template(*tmpl);
    write_file_atomically(a.out, bytes);
    std::printf("template %dx%d from %u examples (%llu training frames) -> %s (%zu bytes)\n", tmpl->size, tmpl->size,
                tmpl->example_count, static_cast<unsigned long long>(training_frames), a.out.c_str(), bytes.size());
    // Held out: frames rendered in memory (--test-seed) and recordings (--test-recording).
    auto test = [&](std::unique_ptr<LabelledDepthSource> source, const std::string& name) {
      UpperBodyDetector detector(tmpl, camera_mount(source->spec()));
      UpperBodyScore score;
      LabelledDepthFrame frame;
      std::uint64_t frames = 0;
      while (source->next(frame)) {
        score_upper_bodies(detector.detect(frame.image), frame.people, scoring, score);
        if (++frames % 20 == 0 && !a.quiet) std::fprintf(stderr, "\rheld-out %s: %llu frames   ", name.c_str(),
                                                         static_cast<unsigned long long>(frames));
      }
      if (!a.quiet) std::fputc('\n', stderr);
      std::printf("\nheld out: %s, %llu frames\n\n%s", name.c_str(), static_cast<unsigned long long>(frames),
                  upper_body_score_table(score).c_str());
    };
    if (a.test_seed != 0)
      test(render_xtion_scene(a.test_scene, a.test_seed, a.test_seconds, a.test_every),
           a.test_scene + " seed " + std::to_string(a.test_seed));
    for (const std::string& dir : a.test_recordings) test(open_xtion_recording(dir, a.test_every), dir);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl train-upper-body: %s\n", e.what());
    return 1;
  }
}

}  // namespace motl::tools
