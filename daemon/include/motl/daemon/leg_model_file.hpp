#pragma once
// The leg classifier's model file (core/leg_classifier.hpp) on disk: where MOTL finds the one it
// ships, and loading it with a clear error. Thread-safe (free functions, no shared state).

#include <memory>
#include <string>

#include "motl/core/leg_classifier.hpp"

namespace motl::daemon {

// The model trained by `motl train-legs` and shipped with MOTL: the installed copy
// (${datadir}/motl/legs/utm30lx.model) or, in a build tree, the source tree's config/legs/.
std::string default_leg_model_path();

// Reads and checks `path` (empty: default_leg_model_path()). Throws std::runtime_error naming
// the file and what is wrong (missing, unreadable, not a leg model, corrupt, another version).
std::shared_ptr<const LegForest> load_leg_model(const std::string& path);

}  // namespace motl::daemon
