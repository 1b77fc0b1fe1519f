#pragma once
// The static detectors' files on disk: the leg classifier's model (core/leg_classifier.hpp) and
// the upper-body detector's depth template (core/upper_body_template.hpp): where MOTL finds the
// ones it ships, and loading them with a clear error. Thread-safe (free functions, no shared
// state).

#include <memory>
#include <string>
#include <vector>

#include "motl/core/leg_classifier.hpp"
#include "motl/core/upper_body_template.hpp"
#include "motl/daemon/perception_config.hpp"

namespace motl::daemon {

// The model trained by `motl train-legs` and shipped with MOTL: the installed copy
// (${datadir}/motl/legs/utm30lx.model) or, in a build tree, the source tree's config/legs/.
std::string default_leg_model_path();

// Reads and checks `path` (empty: default_leg_model_path()). Throws std::runtime_error naming
// the file and what is wrong (missing, unreadable, not a leg model, corrupt, another version).
std::shared_ptr<const LegForest> load_leg_model(const std::string& path);

// The template built by `motl train-upper-body` and shipped with MOTL:
// ${datadir}/motl/upper_body/xtion.template or, in a build tree, the source tree's
// config/upper_body/.
std::string default_upper_body_template_path();

// Reads and checks `path` (empty: default_upper_body_template_path()). Throws
// std::runtime_error naming the file and what is wrong.
std::shared_ptr<const UpperBodyTemplate> load_upper_body_template(const std::string& path);

// The static detectors' files as motld's startup loads them: the leg model when the Hokuyo is
// enabled, the upper-body template (and the detector's options, checked against it) when the
// Xtion is. A file the label mode learns from must load: otherwise std::runtime_error naming it
// (the template's prefixed "xtion: "). One the mode does not use is left null, and `warnings`
// says why (startup logs them, `motld --check-config` prints them).
struct StaticDetectorFiles {
  std::shared_ptr<const LegForest> legs;
  std::shared_ptr<const UpperBodyTemplate> upper_body;
  std::vector<std::string> warnings;
};
StaticDetectorFiles load_static_detector_files(const PerceptionOptions& options, bool hokuyo_enabled,
                                               bool xtion_enabled);

}  // namespace motl::daemon
