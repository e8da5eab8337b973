// latctl-fw under a service manager: a real AF_UNIX datagram socket plays systemd's NOTIFY_SOCKET and records
// what arrives, in order. READY=1 comes first and only after a good start-up; WATCHDOG=1 follows while the loop
// is healthy and stops while it is not (a stall made with SIGSTOP); STOPPING=1 comes last; without NOTIFY_SOCKET
// the firmware starts no extra thread and sends nothing.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "support/scratch.hpp"
#include "support/test_paths.hpp"

extern char** environ;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

fs::path dir() {
  static const fs::path d = latctl::test::process_scratch_dir("latctl_app_service");
  return d;
}

fs::path config(const std::string& name, const std::string& rest = "") {
  const fs::path p = dir() / (name + ".toml");
  std::ofstream(p) << "[firmware]\nvehicle = \"" << latctl::test::vehicle_config("lincoln_mkz").string() << "\"\n"
                   << rest;
  return p;
}

// The manager's end of the notification socket.
class Manager {
 public:
  explicit Manager(const std::string& name) {
    path_ = (dir() / (name + ".sock")).string();
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    path_.copy(a.sun_path, sizeof a.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~Manager() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  Manager(const Manager&) = delete;
  Manager& operator=(const Manager&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

  // Moves what has arrived into messages().
  void poll() {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n < 0) return;
      messages_.emplace_back(buf, static_cast<std::size_t>(n));
    }
  }
  [[nodiscard]] const std::vector<std::string>& messages() const { return messages_; }
  // Polls until a message containing `text` arrived, at most `limit`; true when it did.
  bool wait_for(const std::string& text, std::chrono::milliseconds limit) {
    const auto until = Clock::now() + limit;
    for (;;) {
      poll();
      for (const auto& m : messages_) {
        if (m.find(text) != std::string::npos) return true;
      }
      if (Clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::vector<std::string> messages_;
};

// latctl-fw with `env` added to this process's environment, output into a file.
pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& env, const fs::path& output) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view v(*e);
    if (v.starts_with("NOTIFY_SOCKET=") || v.starts_with("WATCHDOG_")) continue;
    envp.push_back(*e);
  }
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Waits for the child at most `limit` (and kills it then: -1), reading the manager's socket meanwhile as systemd
// would, so that its short queue never fills.
int wait_exit(pid_t pid, std::chrono::seconds limit, Manager* manager = nullptr) {
  const auto until = Clock::now() + limit;
  int status = 0;
  while (Clock::now() < until) {
    if (manager != nullptr) manager->poll();
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

// latctl-fw's command line (behind the cross build's emulator, when there is one).
std::vector<std::string> fw_args(const fs::path& cfg, const std::string& stats) {
  std::vector<std::string> args = latctl::test::program_argv("latctl-fw");
  args.insert(args.end(), {"--config", cfg.string(), "--bus", "null", "--no-mlock", "--stats-json", stats});
  return args;
}

std::uint64_t json_uint(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return ~0ULL;
  return std::stoull(json.substr(at + key.size() + 4));
}

bool has(const std::string& m, const char* text) { return m.find(text) != std::string::npos; }

}  // namespace

TEST(FwService, ReadyThenWatchdogThenStoppingInThatOrder) {
  Manager manager("order");
  const fs::path stats = dir() / "order.json";
  const fs::path out = dir() / "order.txt";
  auto args = fw_args(config("order"), stats.string());
  args.insert(args.end(), {"--duration", "0.6"});
  const pid_t pid = spawn(args, {"NOTIFY_SOCKET=" + manager.path(), "WATCHDOG_USEC=200000"}, out);
  ASSERT_GT(pid, 0);
  ASSERT_EQ(wait_exit(pid, std::chrono::seconds(30), &manager), 0) << latctl::test::read_text(out);
  manager.poll();
  const auto& m = manager.messages();
  ASSERT_GE(m.size(), 3u) << latctl::test::read_text(out);
  EXPECT_EQ(m.front(), "READY=1\nSTATUS=mode OFF, bus ok");
  EXPECT_EQ(m.back(), "STOPPING=1\nSTATUS=stopping after --duration; release frame sent");
  std::uint64_t pings = 0;
  for (std::size_t i = 1; i + 1 < m.size(); ++i) {
    EXPECT_FALSE(has(m[i], "READY=1") || has(m[i], "STOPPING=1")) << m[i];
    pings += has(m[i], "WATCHDOG=1") ? 1 : 0;
  }
  EXPECT_GE(pings, 1u);
  const std::string json = latctl::test::read_text(stats);
  EXPECT_EQ(json_uint(json, "watchdog_pings"), pings) << json;
  EXPECT_EQ(json_uint(json, "watchdog_timeout_ns"), 200'000'000u) << json;
  EXPECT_EQ(json_uint(json, "ping_interval_ns"), 50'000'000u) << json;  // a quarter of WatchdogSec
  EXPECT_EQ(json_uint(json, "notify_failures"), 0u) << json;
  EXPECT_NE(latctl::test::read_text(out).find("watchdog 200 ms"), std::string::npos) << latctl::test::read_text(out);
}

TEST(FwService, AStalledLoopStopsFeedingTheWatchdogUntilItIsHealthyAgain) {
  Manager manager("stall");
  const fs::path stats = dir() / "stall.json";
  const fs::path out = dir() / "stall.txt";
  const fs::path cfg = config("stall", "[watchdog]\nwindow_s = 0.3\nmax_missed_deadlines = 3\n");
  const pid_t pid =
      spawn(fw_args(cfg, stats.string()), {"NOTIFY_SOCKET=" + manager.path(), "WATCHDOG_USEC=100000"}, out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(manager.wait_for("WATCHDOG=1", std::chrono::seconds(20))) << latctl::test::read_text(out);
  // A stall of 150 ms: at least 10 deadlines pass while the process is stopped.
  ::kill(pid, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(pid, SIGCONT);
  const bool unhealthy = manager.wait_for("UNHEALTHY", std::chrono::seconds(20));
  // Healthy again once the misses are 0.3 s old: the status says so and the pings resume.
  std::size_t unhealthy_at = 0;
  bool recovered = false;
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (unhealthy && !recovered && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    manager.poll();
    const auto& m = manager.messages();
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (unhealthy_at == 0 && has(m[i], "UNHEALTHY")) unhealthy_at = i;
      if (unhealthy_at != 0 && i > unhealthy_at && has(m[i], "STATUS=mode OFF, bus ok")) recovered = true;
    }
  }
  ::kill(pid, SIGTERM);
  ASSERT_EQ(wait_exit(pid, std::chrono::seconds(30), &manager), 0) << latctl::test::read_text(out);
  manager.poll();
  const auto& m = manager.messages();
  ASSERT_TRUE(unhealthy) << latctl::test::read_text(out);
  ASSERT_TRUE(recovered) << latctl::test::read_text(out);
  std::size_t i = unhealthy_at;
  EXPECT_EQ(m[i].find("STATUS=mode OFF, bus ok; UNHEALTHY: more than 3 deadlines missed in 300 ms, watchdog not fed"),
            m[i].rfind("STATUS=", 0) == 0 ? 0u : m[i].find("STATUS="))
      << m[i];
  EXPECT_FALSE(has(m[i], "WATCHDOG=1")) << m[i];
  // No ping while unhealthy; the message that says "healthy again" may carry the first ping.
  for (++i; i < m.size() && !has(m[i], "STATUS=mode OFF, bus ok"); ++i) EXPECT_FALSE(has(m[i], "WATCHDOG=1")) << m[i];
  ASSERT_LT(i, m.size());
  bool ping_after = false;
  for (; i < m.size(); ++i) ping_after = ping_after || has(m[i], "WATCHDOG=1");
  EXPECT_TRUE(ping_after);
  EXPECT_EQ(m.back(), "STOPPING=1\nSTATUS=stopping on a signal; release frame sent");
  const std::string json = latctl::test::read_text(stats);
  EXPECT_EQ(json_uint(json, "unhealthy_episodes"), 1u) << json;
  EXPECT_GE(json_uint(json, "missed_deadlines"), 4u) << json;
}

TEST(FwService, AManagerThatDoesNotReadCannotStallTheLoopOrTheShutdown) {
  // Nobody reads this socket: after net.unix.max_dgram_qlen (10) messages every sendmsg() to it blocks.
  Manager manager("deaf");
  const fs::path stats = dir() / "deaf.json";
  const fs::path out = dir() / "deaf.txt";
  const fs::path txlog = dir() / "deaf_tx.log";
  auto args = fw_args(config("deaf"), stats.string());
  // Pings every 25 ms: the queue is full after about 0.25 s of the 1.5 s run.
  args.insert(args.end(), {"--duration", "1.5", "--tx-log", txlog.string()});
  const pid_t pid = spawn(args, {"NOTIFY_SOCKET=" + manager.path(), "WATCHDOG_USEC=100000"}, out);
  ASSERT_GT(pid, 0);
  ASSERT_EQ(wait_exit(pid, std::chrono::seconds(30)), 0)
      << latctl::test::read_text(out);  // no manager->poll(): it stays deaf
  EXPECT_NE(latctl::test::read_text(out).find("exiting without STOPPING=1"), std::string::npos)
      << latctl::test::read_text(out);
  // The loop ran its whole duration (a loop blocked on the socket would have stopped after about 25 cycles),
  // and the last frame it sent is the release.
  const std::string json = latctl::test::read_text(stats);
  EXPECT_GT(json_uint(json, "cycles") + json_uint(json, "missed_deadlines"), 100u) << json;
  const std::string tx = latctl::test::read_text(txlog);
  ASSERT_FALSE(tx.empty());
  const std::string last = tx.substr(tx.rfind('\n', tx.size() - 2) + 1);
  EXPECT_NE(last.find(" 200#"), std::string::npos) << last;  // STEERING_COMMAND
}

TEST(FwService, NoReadyWhenStartUpFails) {
  Manager manager("fail");
  const fs::path out = dir() / "fail.txt";
  const fs::path cfg = config("fail", "[watchdog]\nmax_missed_deadlines = 5000\n");
  const pid_t pid = spawn(fw_args(cfg, (dir() / "fail.json").string()), {"NOTIFY_SOCKET=" + manager.path()}, out);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(wait_exit(pid, std::chrono::seconds(30)), 2);
  manager.poll();
  EXPECT_TRUE(manager.messages().empty()) << manager.messages().front();
  EXPECT_NE(latctl::test::read_text(out).find("watchdog.max_missed_deadlines"), std::string::npos)
      << latctl::test::read_text(out);
  EXPECT_NE(latctl::test::read_text(out).find("5000"), std::string::npos) << latctl::test::read_text(out);
}

TEST(FwService, WatchdogKeysAreCheckedLikeEveryOtherKey) {
  for (const auto& [body, key] :
       std::vector<std::pair<std::string, std::string>>{{"window_s = 0.001", "watchdog.window_s"},
                                                        {"window_s = 90.0", "watchdog.window_s"},
                                                        {"max_missed_deadlines = -1", "watchdog.max_missed_deadlines"},
                                                        {"bus_fault_s = 0.0", "watchdog.bus_fault_s"},
                                                        {"bus_fault_s = 4000.0", "watchdog.bus_fault_s"},
                                                        {"bus_fault_after_s = 1.0", "bus_fault_after_s"}}) {
    const fs::path cfg = config("bad_watchdog", "[watchdog]\n" + body + "\n");
    const auto r = latctl::test::run_command(latctl::test::program("latctl-fw") + " --config " + cfg.string() +
                                             " --bus null --duration 0.05 --no-mlock");
    EXPECT_EQ(r.exit_code, 2) << body << ": " << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << body << ": " << r.output;
    EXPECT_NE(r.output.find("bad_watchdog.toml"), std::string::npos) << r.output;
  }
}

// Threads of a running latctl-fw, counted once its start-up report is complete.
std::size_t threads_while_running(const std::vector<std::string>& env, const std::string& name) {
  const fs::path out = dir() / (name + ".txt");
  const pid_t pid = spawn(fw_args(config(name), (dir() / (name + ".json")).string()), env, out);
  EXPECT_GT(pid, 0);
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (latctl::test::read_text(out).find("latctl-fw: rt:") == std::string::npos && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::size_t threads = 0;
  for ([[maybe_unused]] const auto& t : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) ++threads;
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid, std::chrono::seconds(30)), 0) << latctl::test::read_text(out);
  return threads;
}

TEST(FwService, WithoutNotifySocketNoThreadAndNothingSent) {
  // Relative to a run under a manager, so that an emulator's own threads (qemu-user in the cross build) cancel out.
  Manager manager("threads");
  const std::size_t with_manager = threads_while_running({"NOTIFY_SOCKET=" + manager.path()}, "threads_notify");
  const std::size_t plain = threads_while_running({"WATCHDOG_USEC=200000"}, "plain");
  EXPECT_EQ(with_manager, plain + 1) << "the notification thread, and only with NOTIFY_SOCKET";
  const std::string json = latctl::test::read_text(dir() / "plain.json");
  EXPECT_NE(json.find("\"notify\": false"), std::string::npos) << json;
  EXPECT_EQ(json_uint(json, "watchdog_pings"), 0u) << json;
  EXPECT_EQ(json_uint(json, "status_updates"), 0u) << json;
  EXPECT_EQ(latctl::test::read_text(dir() / "plain.txt").find("service manager"), std::string::npos)
      << latctl::test::read_text(dir() / "plain.txt");
}
