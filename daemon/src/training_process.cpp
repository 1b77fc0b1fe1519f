#include "motl/daemon/training_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "motl/core/model_codec.hpp"
#include "motl/core/training_request_codec.hpp"
#include "motl/daemon/fd_io.hpp"

extern char** environ;

namespace motl::daemon {
namespace {

// Reply on the pipe: one tag byte, then the serialised model (kModelTag) or an error text.
constexpr std::uint8_t kModelTag = 'M';
constexpr std::uint8_t kErrorTag = 'E';

void reap(pid_t pid, int* status) {
  while (::waitpid(pid, status, 0) < 0 && errno == EINTR) {
  }
}

std::string describe_exit(int status) {
  if (WIFSIGNALED(status)) return "the training process was killed by signal " + std::to_string(WTERMSIG(status));
  if (WIFEXITED(status)) return "the training process exited with status " + std::to_string(WEXITSTATUS(status));
  return "the training process ended abnormally";
}

bool executable(const std::string& path) { return !path.empty() && ::access(path.c_str(), X_OK) == 0; }

// The request as an anonymous file (memfd) on the child's stdin: written whole before the
// spawn, so neither side can block the other on a full pipe. Returns -1 and sets `error`.
int request_file(const std::vector<std::uint8_t>& request, std::string& error) {
  const int fd = ::memfd_create("motl-training-request", MFD_CLOEXEC);
  if (fd < 0) {
    error = std::string("memfd_create: ") + std::strerror(errno);
    return -1;
  }
  if (!write_all(fd, request.data(), request.size()) || ::lseek(fd, 0, SEEK_SET) != 0) {
    error = std::string("writing the training request: ") + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

// posix_spawn of the trainer with stdin = request_fd, stdout = reply_fd, stderr inherited (a
// crash report reaches motld's journal), nothing else open, default signal dispositions and an
// empty signal mask (motld's threads block the signals it waits for). Returns 0 or an errno.
int spawn_trainer(const std::string& trainer, const std::vector<std::string>& args, int request_fd, int reply_fd,
                  pid_t* pid) {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawnattr_init(&attr);
  ::posix_spawn_file_actions_adddup2(&actions, request_fd, STDIN_FILENO);
  ::posix_spawn_file_actions_adddup2(&actions, reply_fd, STDOUT_FILENO);
  // A trainer outliving a crashed motld (it is SIGKILLed with it, but at SCHED_IDLE it may wait
  // to be scheduled to die) must not keep motld's UDP ports bound: the restart would fail.
  ::posix_spawn_file_actions_addclosefrom_np(&actions, STDERR_FILENO + 1);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int s : {SIGTERM, SIGINT, SIGHUP, SIGPIPE, SIGCHLD, SIGUSR1, SIGUSR2}) sigaddset(&defaults, s);
  ::posix_spawnattr_setsigmask(&attr, &none);
  ::posix_spawnattr_setsigdefault(&attr, &defaults);
  ::posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(trainer.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int rc = ::posix_spawn(pid, trainer.c_str(), &actions, &attr, argv.data(), environ);
  ::posix_spawnattr_destroy(&attr);
  ::posix_spawn_file_actions_destroy(&actions);
  return rc;
}

}  // namespace

std::string default_trainer_path() {
  // Installed: at its place relative to the running program (bin/ -> libexec/motl/), which also
  // holds for a package unpacked elsewhere. Else the build tree's (tests, motld run from build/).
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::string installed = (self.parent_path() / MOTL_TRAINER_FROM_BINDIR / "motl-train").lexically_normal();
    if (executable(installed)) return installed;
  }
  if (executable(MOTL_BUILD_TRAINER)) return MOTL_BUILD_TRAINER;
  return MOTL_INSTALLED_TRAINER;
}

ChildTrainingResult train_in_child(const std::vector<Sample>& samples, const SvmOptions& svm, std::uint32_t iteration,
                                   const ChildTrainingOptions& options, int cancel_fd,
                                   const std::function<void()>& while_waiting) {
  ChildTrainingResult result;
  const std::string trainer = options.trainer.empty() ? default_trainer_path() : options.trainer;
  if (!executable(trainer)) {
    result.error = "the training program " + trainer + " is missing or not executable (" + std::strerror(errno) +
                   "): is MOTL installed whole?";
    return result;
  }
  const int request_fd = request_file(serialize_training_request(samples, svm, iteration), result.error);
  if (request_fd < 0) return result;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    result.error = std::string("pipe: ") + std::strerror(errno);
    ::close(request_fd);
    return result;
  }
  std::vector<std::string> args{"--parent", std::to_string(::getpid())};
  if (options.idle_priority) args.emplace_back("--idle");
  if (options.hold.count() > 0) {
    args.emplace_back("--hold-ms");
    args.push_back(std::to_string(options.hold.count()));
  }
  pid_t pid = -1;
  const int spawned = spawn_trainer(trainer, args, request_fd, fds[1], &pid);
  ::close(request_fd);
  ::close(fds[1]);
  if (spawned != 0) {
    result.error = "cannot start the training program " + trainer + ": " + std::strerror(spawned);
    ::close(fds[0]);
    return result;
  }

  std::vector<std::uint8_t> reply;
  std::uint8_t buffer[65536];
  bool cancelled = false;
  for (;;) {
    pollfd watched[2] = {{fds[0], POLLIN, 0}, {cancel_fd, POLLIN, 0}};
    const int ready = ::poll(watched, 2, while_waiting ? 50 : -1);
    if (ready == 0) {
      while_waiting();
      continue;
    }
    if (ready < 0) {
      if (errno == EINTR) continue;
      result.error = std::string("poll: ") + std::strerror(errno);
      cancelled = true;  // cannot wait for it any more: kill it
      break;
    }
    if (watched[1].revents != 0) {
      cancelled = true;
      break;
    }
    if (watched[0].revents == 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child wrote everything and exited (or died)
    reply.insert(reply.end(), buffer, buffer + n);
  }
  ::close(fds[0]);
  int status = 0;
  if (cancelled) {
    ::kill(pid, SIGKILL);
    reap(pid, &status);
    if (result.error.empty()) result.outcome = ChildTrainingResult::Outcome::kCancelled;
    return result;
  }
  reap(pid, &status);
  if (!reply.empty() && reply.front() == kErrorTag) {
    result.error.assign(reply.begin() + 1, reply.end());
    return result;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || reply.empty() || reply.front() != kModelTag) {
    result.error = describe_exit(status);
    return result;
  }
  try {
    reply.erase(reply.begin());
    result.model = std::make_shared<const Model>(deserialize(reply));
    result.outcome = ChildTrainingResult::Outcome::kTrained;
  } catch (const std::exception& e) {
    result.error = std::string("the training process sent an unreadable model: ") + e.what();
  }
  return result;
}

}  // namespace motl::daemon
