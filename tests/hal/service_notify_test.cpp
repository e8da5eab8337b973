// hal::ServiceNotifier against a real AF_UNIX datagram socket standing in for the service manager's: the exact
// messages sd_notify(3) delivers, the watchdog deadline taken from WATCHDOG_USEC only for this process, no
// message and no syscall-visible effect without NOTIFY_SOCKET, and no allocation in the calls the loop makes.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "latctl/hal/service_notify.hpp"
#include "support/alloc_counter.hpp"

using latctl::hal::ServiceNotifier;
namespace fs = std::filesystem;

namespace {

// A bound datagram socket at a fresh path; NOTIFY_SOCKET names it while the object lives.
class FakeManagerSocket {
 public:
  FakeManagerSocket() {
    path_ = (fs::temp_directory_path() / ("latctl_notify_" + std::to_string(::getpid()) + ".sock")).string();
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    path_.copy(a.sun_path, sizeof a.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  ~FakeManagerSocket() {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  FakeManagerSocket(const FakeManagerSocket&) = delete;
  FakeManagerSocket& operator=(const FakeManagerSocket&) = delete;

  // Reads and counts the datagrams waiting, without allocating.
  std::size_t count_waiting() const {
    std::size_t k = 0;
    char buf[512];
    while (::recv(fd_, buf, sizeof buf, 0) >= 0) ++k;
    return k;
  }

  // Every datagram waiting, in order.
  std::vector<std::string> drain() const {
    std::vector<std::string> out;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n < 0) break;
      out.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

void clear_watchdog_env() {
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
}

}  // namespace

TEST(ServiceNotifier, WithoutNotifySocketItIsDisabledAndSendsNothing) {
  ::unsetenv("NOTIFY_SOCKET");
  ::setenv("WATCHDOG_USEC", "500000", 1);  // a watchdog without a socket to ping is no watchdog
  ServiceNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_EQ(n.watchdog_timeout_ns(), 0);
  EXPECT_FALSE(n.ready("x"));
  EXPECT_FALSE(n.watchdog());
  EXPECT_FALSE(n.stopping("x"));
  EXPECT_EQ(n.sent(), 0u);
  EXPECT_EQ(n.failures(), 0u);  // disabled is not a failure
  clear_watchdog_env();
}

TEST(ServiceNotifier, DeliversEachMessageAsOneDatagram) {
  FakeManagerSocket manager;
  clear_watchdog_env();
  ServiceNotifier n;
  ASSERT_TRUE(n.enabled());
  EXPECT_EQ(n.watchdog_timeout_ns(), 0);  // no WatchdogSec=
  EXPECT_TRUE(n.ready("mode OFF"));
  EXPECT_TRUE(n.watchdog());
  EXPECT_TRUE(n.watchdog("mode ACTIVE"));
  EXPECT_TRUE(n.status("mode STANDBY; bus ok"));
  EXPECT_TRUE(n.stopping("stopping"));
  const std::vector<std::string> want = {"READY=1\nSTATUS=mode OFF", "WATCHDOG=1", "WATCHDOG=1\nSTATUS=mode ACTIVE",
                                         "STATUS=mode STANDBY; bus ok", "STOPPING=1\nSTATUS=stopping"};
  EXPECT_EQ(manager.drain(), want);
  EXPECT_EQ(n.sent(), 5u);
}

TEST(ServiceNotifier, AStatusIsOneLineAndBounded) {
  FakeManagerSocket manager;
  ServiceNotifier n;
  // A newline would smuggle in another assignment.
  EXPECT_TRUE(n.status("bus fault\nREADY=1"));
  const std::string long_text(ServiceNotifier::kMaxStatus + 50, 'x');
  EXPECT_TRUE(n.stopping(long_text.c_str()));
  const auto got = manager.drain();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], "STATUS=bus fault READY=1");
  EXPECT_EQ(got[1], "STOPPING=1\nSTATUS=" + std::string(ServiceNotifier::kMaxStatus, 'x'));
}

TEST(ServiceNotifier, WatchdogDeadlineIsTakenOnlyForThisProcess) {
  FakeManagerSocket manager;
  ::setenv("WATCHDOG_USEC", "300000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  EXPECT_EQ(ServiceNotifier().watchdog_timeout_ns(), 300'000'000);
  ::unsetenv("WATCHDOG_PID");  // no PID: meant for whoever reads it
  EXPECT_EQ(ServiceNotifier().watchdog_timeout_ns(), 300'000'000);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);  // meant for another process
  EXPECT_EQ(ServiceNotifier().watchdog_timeout_ns(), 0);
  clear_watchdog_env();
}

TEST(ServiceNotifier, AManagerThatIsGoneIsCountedNotFatal) {
  ::setenv("NOTIFY_SOCKET", "/nonexistent/latctl-notify.sock", 1);
  ServiceNotifier n;
  EXPECT_TRUE(n.enabled());
  EXPECT_FALSE(n.watchdog());
  EXPECT_EQ(n.failures(), 1u);
  EXPECT_NE(n.last_error(), 0);
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(ServiceNotifier, TheLoopsCallsAllocateNothing) {
  FakeManagerSocket manager;
  ServiceNotifier n;
  (void)n.watchdog();  // first call: any lazy set-up in libc or libsystemd happens outside the counted stretch
  (void)manager.drain();
  // The socket's queue is short (net.unix.max_dgram_qlen, and a full queue blocks the sender, as it would block on
  // a stuck manager): read each message back right away, into a fixed buffer.
  std::size_t received = 0;
  const std::size_t before = latctl::test::allocation_count();
  for (int i = 0; i < 200; ++i) {
    (void)n.watchdog();
    (void)n.watchdog("mode ACTIVE, bus ok");
    (void)n.status("mode RAMP_OUT, bus error-passive");
    received += manager.count_waiting();
  }
  const std::size_t allocations = latctl::test::allocation_count() - before;
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(received, 600u);
  EXPECT_EQ(n.failures(), 0u);
}
