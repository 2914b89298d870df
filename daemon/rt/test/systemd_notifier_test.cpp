// SystemdNotifier against a fake NOTIFY_SOCKET: a unix datagram socket bound
// in a temp dir, as systemd's would be.

#include "softgrasp/rt/systemd_notifier.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::rt {
namespace {

class FakeNotifySocket {
 public:
  explicit FakeNotifySocket(const std::filesystem::path& path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) ADD_FAILURE() << "bind " << path;
  }
  ~FakeNotifySocket() { close(fd_); }
  FakeNotifySocket(const FakeNotifySocket&) = delete;
  FakeNotifySocket& operator=(const FakeNotifySocket&) = delete;

  /// The next datagram, or "" after 2 s.
  std::string receive() const {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 2000) <= 0) return {};
    char buf[4096];
    const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }
  [[nodiscard]] bool has_pending() const {
    pollfd p{fd_, POLLIN, 0};
    return poll(&p, 1, 0) > 0;
  }

 private:
  int fd_ = -1;
};

class SystemdNotifierTest : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
  }
  void TearDown() override { SetUp(); }
  test_support::TempDir dir_;
};

TEST_F(SystemdNotifierTest, SendsReadyStatusWatchdogStopping) {
  const auto path = dir_.path() / "notify.sock";
  FakeNotifySocket sock(path);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  SystemdNotifier notifier;
  ASSERT_TRUE(notifier.enabled());
  EXPECT_TRUE(notifier.ready());
  EXPECT_EQ(sock.receive(), "READY=1");
  EXPECT_TRUE(notifier.status("mode: idle"));
  EXPECT_EQ(sock.receive(), "STATUS=mode: idle");
  EXPECT_TRUE(notifier.watchdog());
  EXPECT_EQ(sock.receive(), "WATCHDOG=1");
  EXPECT_TRUE(notifier.stopping());
  EXPECT_EQ(sock.receive(), "STOPPING=1");
}

TEST_F(SystemdNotifierTest, WatchdogIntervalIsHalfTheTimeout) {
  const auto path = dir_.path() / "notify.sock";
  FakeNotifySocket sock(path);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  setenv("WATCHDOG_USEC", "3000000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  SystemdNotifier notifier;
  ASSERT_TRUE(notifier.watchdog_timeout().has_value());
  EXPECT_EQ(notifier.watchdog_timeout()->count(), 3'000'000);
  EXPECT_EQ(notifier.pet_interval(std::chrono::seconds(1)).count(), 1'500'000);
}

TEST_F(SystemdNotifierTest, WatchdogForAnotherPidIsIgnored) {
  const auto path = dir_.path() / "notify.sock";
  FakeNotifySocket sock(path);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  setenv("WATCHDOG_USEC", "3000000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
  SystemdNotifier notifier;
  EXPECT_FALSE(notifier.watchdog_timeout().has_value());
  EXPECT_EQ(notifier.pet_interval(std::chrono::seconds(1)).count(), 1'000'000);
}

TEST_F(SystemdNotifierTest, NoSocketMeansNoOp) {
  const auto path = dir_.path() / "notify.sock";
  FakeNotifySocket sock(path);  // exists, but not announced
  SystemdNotifier notifier;
  EXPECT_FALSE(notifier.enabled());
  EXPECT_FALSE(notifier.ready());
  EXPECT_FALSE(notifier.watchdog());
  EXPECT_FALSE(notifier.watchdog_timeout().has_value());
  EXPECT_FALSE(sock.has_pending());
}

}  // namespace
}  // namespace softgrasp::rt
