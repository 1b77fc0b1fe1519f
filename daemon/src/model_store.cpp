#include "motl/daemon/model_store.hpp"

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "motl/core/learner_state_codec.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/daemon/test_hooks.hpp"

namespace motl::daemon {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void fail(const std::string& what, const fs::path& path, int error) {
  throw StoreError(what + " " + path.string() + ": " + std::strerror(error));
}

void fsync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("cannot open directory", dir, errno);
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) fail("fsync of directory", dir, error);
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw StoreError("cannot create state directory " + dir.string() + ": " + ec.message());
}

using Validator = bool (*)(const std::vector<std::uint8_t>&);

bool valid_model(const std::vector<std::uint8_t>& bytes) {
  try {
    (void)deserialize(bytes);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool valid_state(const std::vector<std::uint8_t>& bytes) {
  try {
    (void)deserialize_learner_state(bytes);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// Saves `bytes` as dir/name after moving the current dir/name to dir/prev, but only when the
// current one is itself valid: a corrupted current file never replaces a good previous one.
void save_with_previous(const fs::path& dir, const char* name, const char* prev, Validator valid,
                        const std::vector<std::uint8_t>& bytes) {
  ensure_directory(dir);
  const fs::path target = dir / name;
  // Write the new version completely before touching the current one.
  const fs::path temp = dir / (std::string(name) + ".tmp." + std::to_string(::getpid()));
  {
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail("cannot create", temp, errno);
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int error = n < 0 ? errno : EIO;
        ::close(fd);
        ::unlink(temp.c_str());
        fail("write to", temp, error);
      }
      done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) {
      const int error = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      fail("fsync of", temp, error);
    }
    // close can report a deferred write error (NFS, quota): check it.
    if (::close(fd) != 0) {
      const int error = errno;
      ::unlink(temp.c_str());
      fail("close of", temp, error);
    }
  }
  // Test hook: the model's and the sample store's saves (not the start's probe or the iteration
  // copies) can be held here, where a SIGKILL leaves the temp file behind.
  if (prev != nullptr) stall_while_asked("save");
  bool rotate = prev != nullptr && ::access(target.c_str(), F_OK) == 0;
  if (rotate && valid != nullptr) {
    try {
      rotate = valid(read_whole_file(target));
    } catch (const StoreError&) {
      rotate = false;
    }
  }
  if (rotate) {
    if (::rename(target.c_str(), (dir / prev).c_str()) != 0) {
      const int error = errno;
      ::unlink(temp.c_str());
      fail("rename to previous of", target, error);
    }
  }
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    fail("rename over", target, error);
  }
  fsync_directory(dir);
}

template <typename Decode>
auto load_first(const fs::path& dir, std::initializer_list<const char*> names, Decode decode,
                std::vector<std::string>& refused, fs::path& from) -> decltype(decode(std::vector<std::uint8_t>{})) {
  for (const char* name : names) {
    const fs::path path = dir / name;
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    try {
      auto result = decode(read_whole_file(path));
      from = path;
      return result;
    } catch (const std::exception& e) {
      refused.push_back(path.string() + ": " + e.what());
    }
  }
  return {};
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  save_with_previous(dir, path.filename().c_str(), nullptr, nullptr, bytes);
}

std::vector<std::uint8_t> read_whole_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("cannot open", path, errno);
  std::vector<std::uint8_t> bytes;
  std::uint8_t buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      fail("read of", path, error);
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  ::close(fd);
  return bytes;
}

std::size_t remove_stale_temp_files(const fs::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos && entry.is_regular_file(ec)) {
      if (fs::remove(entry.path(), ec)) ++removed;
    }
  }
  return removed;
}

void save_model(const fs::path& dir, const Model& model, bool keep_iteration_copy) {
  const std::vector<std::uint8_t> bytes = serialize(model);
  if (keep_iteration_copy) {
    ensure_directory(dir);
    write_file_atomically(dir / ("model-" + std::to_string(model.iteration()) + ".bin"), bytes);
  }
  save_with_previous(dir, kModelFileName, kPreviousModelFileName, &valid_model, bytes);
}

LoadedModel load_latest_model(const fs::path& dir) {
  LoadedModel loaded;
  loaded.model = load_first(
      dir, {kModelFileName, kPreviousModelFileName},
      [](const std::vector<std::uint8_t>& bytes) { return std::make_shared<const Model>(deserialize(bytes)); },
      loaded.refused, loaded.path);
  return loaded;
}

void save_learner_state(const fs::path& dir, const LearnerState& state) {
  save_with_previous(dir, kSampleStoreFileName, kPreviousSampleStoreFileName, &valid_state,
                     serialize_learner_state(state));
}

LoadedLearnerState load_learner_state(const fs::path& dir) {
  LoadedLearnerState loaded;
  loaded.state = load_first(
      dir, {kSampleStoreFileName, kPreviousSampleStoreFileName},
      [](const std::vector<std::uint8_t>& bytes) { return std::optional<LearnerState>(deserialize_learner_state(bytes)); },
      loaded.refused, loaded.path);
  return loaded;
}

}  // namespace motl::daemon
