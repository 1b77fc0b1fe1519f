#include "motl/daemon/sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace motl::daemon {
namespace {

namespace fs = std::filesystem;

// A datagram socket standing in for systemd's notification socket.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, name.c_str(), name.size());
    if (name[0] == '@') a.sun_path[0] = '\0';
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a),
                    static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())) == 0;
    timeval timeout{2, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~NotifySocket() { ::close(fd_); }
  bool bound() const { return bound_; }
  std::string receive() {
    char buffer[512];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "";
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

TEST(SdNotifyTest, IsANoOpOutsideSystemd) {
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(sd_notify("READY=1"));
}

TEST(SdNotifyTest, SendsTheStateToAPathSocket) {
  std::string dir = (fs::temp_directory_path() / "motl-notify-XXXXXX").string();
  ASSERT_NE(::mkdtemp(dir.data()), nullptr);
  const std::string path = dir + "/notify";
  {
    NotifySocket socket(path);
    ASSERT_TRUE(socket.bound());
    ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
    EXPECT_TRUE(sd_notify("READY=1\nSTATUS=ok"));
    EXPECT_EQ(socket.receive(), "READY=1\nSTATUS=ok");
  }
  ::unsetenv("NOTIFY_SOCKET");
  fs::remove_all(dir);
}

TEST(SdNotifyTest, SendsTheStateToAnAbstractSocket) {
  const std::string name = "@motl-notify-test-" + std::to_string(::getpid());
  NotifySocket socket(name);
  ASSERT_TRUE(socket.bound());
  ::setenv("NOTIFY_SOCKET", name.c_str(), 1);
  EXPECT_TRUE(sd_notify("WATCHDOG=1"));
  EXPECT_EQ(socket.receive(), "WATCHDOG=1");
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(SdNotifyTest, ReadsTheWatchdogPeriodForThisProcessOnly) {
  ::unsetenv("WATCHDOG_PID");
  ::unsetenv("WATCHDOG_USEC");
  EXPECT_FALSE(sd_watchdog_period().has_value());
  ::setenv("WATCHDOG_USEC", "5000000", 1);
  ASSERT_TRUE(sd_watchdog_period().has_value());
  EXPECT_EQ(sd_watchdog_period()->count(), 5000000);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  EXPECT_TRUE(sd_watchdog_period().has_value());
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(sd_watchdog_period().has_value());
  ::unsetenv("WATCHDOG_PID");
  ::setenv("WATCHDOG_USEC", "soon", 1);
  EXPECT_FALSE(sd_watchdog_period().has_value());
  ::unsetenv("WATCHDOG_USEC");
}

}  // namespace
}  // namespace motl::daemon
