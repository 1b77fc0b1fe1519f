// motl-train: one SVM training for motld, in a process of its own (training_process.hpp).
//
// motld starts it with posix_spawn, the training request (training_request_codec.hpp) on its
// standard input and a pipe on its standard output. It trains, writes one tag byte and the
// serialised model ('M', model_codec.hpp) or an error text ('E'), and exits 0. It is not meant to
// be run by hand, but it can be: `motl-train < request > reply`.
//
// A fresh process, not a fork of the multithreaded daemon: nothing it runs can meet a lock that
// another thread of motld held at the fork (the allocator's, the logger's, a sanitizer runtime's).

#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "motl/core/model_codec.hpp"
#include "motl/core/svm_model.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/core/training_request_codec.hpp"
#include "motl/daemon/fd_io.hpp"

namespace {

constexpr std::uint8_t kModelTag = 'M';
constexpr std::uint8_t kErrorTag = 'E';
// Far above a full store (4,200 samples of 245 bytes); a larger input is not a request of motld's.
constexpr std::size_t kMaxRequestBytes = std::size_t{1} << 30;

// Empty on success, else why the request could not be read.
std::string read_all(int fd, std::vector<std::uint8_t>& out) {
  std::uint8_t buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return std::strerror(errno);
    if (n == 0) return {};
    if (out.size() + static_cast<std::size_t>(n) > kMaxRequestBytes) return "more than 1 GiB";
    out.insert(out.end(), buffer, buffer + n);
  }
}

void lower_priority() {
  sched_param param{};
  if (::sched_setscheduler(0, SCHED_IDLE, &param) != 0) (void)::setpriority(PRIO_PROCESS, 0, 19);
}

std::vector<std::uint8_t> error_reply(const std::string& text) {
  std::vector<std::uint8_t> reply(1 + text.size());
  reply[0] = kErrorTag;
  std::copy(text.begin(), text.end(), reply.begin() + 1);
  return reply;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"motl-train: one SVM training for motld (request on stdin, model on stdout)"};
  long parent = 0;
  bool idle = false;
  long hold_ms = 0;
  app.add_option("--parent", parent, "die if this process is not (any longer) the parent")->check(CLI::PositiveNumber);
  app.add_flag("--idle", idle, "train at SCHED_IDLE (nice 19 where that is refused)");
  app.add_option("--hold-ms", hold_ms, "wait this long before training (a test hook)")->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (parent != 0) {
    // Die with motld's learner thread; if it already ended between the spawn and here, stop now.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != static_cast<pid_t>(parent)) return 3;
  }
  motl::discard_libsvm_output();
  if (idle) lower_priority();
  if (hold_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(hold_ms));

  std::vector<std::uint8_t> reply;
  std::vector<std::uint8_t> request;
  const std::string unreadable = read_all(STDIN_FILENO, request);
  if (!unreadable.empty()) {
    reply = error_reply("the training process could not read its request: " + unreadable);
  } else {
    try {
      const motl::TrainingRequest job = motl::deserialize_training_request(request);
      request = {};
      const motl::Model model = motl::train_svm(job.samples, job.svm, job.iteration);
      reply = motl::serialize(model);
      reply.insert(reply.begin(), kModelTag);
    } catch (const std::exception& e) {
      reply = error_reply(e.what());
    }
  }
  return motl::daemon::write_all(STDOUT_FILENO, reply.data(), reply.size()) ? 0 : 4;
}
