#pragma once
// Learned state on disk, in the state directory (ARCHITECTURE.md "Persistence and safety"):
//
//   model.bin / model.prev      the current and the previous classifier (core model_codec.hpp)
//   model-<iteration>.bin       optional copy of every iteration (offline runs, audits)
//   samples.bin / samples.prev  the sample store: the whole LearnerState (learner_state_codec.hpp)
//
// Every file is written by write_file_atomically (reference/reliability-and-performance.md §4.5):
// FILE.tmp.<pid> in the same directory, O_CLOEXEC, full write, fsync, checked close, rename over
// FILE, fsync of the directory. A save first renames the current FILE to its .prev (only when
// the current FILE is itself valid, so a corrupted file never replaces a good .prev), so a crash
// at any moment leaves FILE, or (between the two renames) only FILE.prev holding the last good
// version: loaders fall back to .prev, so what is loaded is always old or new, never partial.
// Bad files are refused by their envelope (checksums, lengths, versions) and never overwritten
// by the loader; the next save replaces them.
//
// Thread-safety: free functions; concurrent saves to the same directory are not supported (one
// learner thread owns the directory). Loads may run concurrently with each other.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "motl/core/batch_learner.hpp"
#include "motl/core/svm_model.hpp"

namespace motl::daemon {

inline constexpr const char* kModelFileName = "model.bin";
inline constexpr const char* kPreviousModelFileName = "model.prev";
inline constexpr const char* kSampleStoreFileName = "samples.bin";
inline constexpr const char* kPreviousSampleStoreFileName = "samples.prev";

// An I/O failure while saving; what() names the file and the failing call with errno's text.
// The previous files are left as they were.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The atomic replace recipe above (without the .prev step). Throws StoreError; on failure the
// temp file is removed and `path` is untouched.
void write_file_atomically(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);
// Throws StoreError when the file cannot be read.
std::vector<std::uint8_t> read_whole_file(const std::filesystem::path& path);
// Removes leftovers of interrupted saves (*.tmp.*) in `dir`; returns how many. Call at start.
std::size_t remove_stale_temp_files(const std::filesystem::path& dir);

// Saves `model` as model.bin (the old one becomes model.prev); with `keep_iteration_copy` also
// model-<iteration>.bin. Creates `dir` if needed. Throws StoreError.
void save_model(const std::filesystem::path& dir, const Model& model, bool keep_iteration_copy = false);

struct LoadedModel {
  std::shared_ptr<const Model> model;   // nullptr: nothing loadable (run untrained)
  std::filesystem::path path;           // the file it came from
  std::vector<std::string> refused;     // "FILE: reason" for every file tried and refused
};
// model.bin, else model.prev. Never throws for bad or missing files.
LoadedModel load_latest_model(const std::filesystem::path& dir);

void save_learner_state(const std::filesystem::path& dir, const LearnerState& state);

struct LoadedLearnerState {
  std::optional<LearnerState> state;
  std::filesystem::path path;
  std::vector<std::string> refused;
};
// samples.bin, else samples.prev. Never throws for bad or missing files.
LoadedLearnerState load_learner_state(const std::filesystem::path& dir);

}  // namespace motl::daemon
