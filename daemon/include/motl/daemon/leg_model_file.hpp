#pragma once
// The static detectors' files on disk: the leg classifier's model (core/leg_classifier.hpp) and
// the upper-body detector's depth template (core/upper_body_template.hpp): where MOTL finds the
// ones it ships, and loading them with a clear error. Thread-safe (free functions, no shared
// state).

#include <memory>
#include <string>

#include "motl/core/leg_classifier.hpp"
#include "motl/core/upper_body_template.hpp"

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

}  // namespace motl::daemon
