// The periodic timer's skip-ahead arithmetic (pure), the timer's invariants (which hold however slow or loaded
// the machine is: no timed assertions), and the RT set-up helpers' reports.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>
#include <thread>

#include "latctl/hal/clock.hpp"
#include "latctl/hal/periodic_timer.hpp"
#include "latctl/hal/rt_setup.hpp"

using namespace latctl::hal;

TEST(SkipAhead, OnTimeDeadlinesAreKept) {
  constexpr SkipAhead a = skip_ahead(1000, 10, 995);
  static_assert(a.deadline_ns == 1000 && a.missed == 0);
  EXPECT_EQ(skip_ahead(1000, 10, 1000).deadline_ns, 1000);  // exactly at the deadline: on time
  EXPECT_EQ(skip_ahead(1000, 10, 1000).missed, 0U);
}

TEST(SkipAhead, LateSchedulesJumpToTheNextGridDeadlineNotABurst) {
  // Planned 1000, period 10. Now 1001: the 1000 deadline is missed, next on the grid is 1010.
  SkipAhead s = skip_ahead(1000, 10, 1001);
  EXPECT_EQ(s.deadline_ns, 1010);
  EXPECT_EQ(s.missed, 1U);
  // Now 1010: 1000 missed, 1010 is exactly now and on time.
  s = skip_ahead(1000, 10, 1010);
  EXPECT_EQ(s.deadline_ns, 1010);
  EXPECT_EQ(s.missed, 1U);
  // Now 1035: 1000, 1010, 1020, 1030 missed; next 1040.
  s = skip_ahead(1000, 10, 1035);
  EXPECT_EQ(s.deadline_ns, 1040);
  EXPECT_EQ(s.missed, 4U);
  // 100 Hz, 2.5 s stall.
  s = skip_ahead(5'000'000'000, 10'000'000, 7'500'000'001);
  EXPECT_EQ(s.deadline_ns, 7'510'000'000);
  EXPECT_EQ(s.missed, 251U);
  EXPECT_EQ(skip_ahead(1000, 0, 5000).deadline_ns, 1000);  // a zero period is never divided by
}

TEST(SkipAhead, PropertyResultIsOnTheGridNotInThePastAndLessThanAPeriodAhead) {
  std::uint64_t x = 88172645463325252ULL;
  for (int i = 0; i < 100000; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    const std::int64_t period = 1 + static_cast<std::int64_t>(x % 20'000'000);
    const std::int64_t planned = static_cast<std::int64_t>((x >> 20) % 1'000'000'000'000ULL);
    const std::int64_t now = planned - 50'000'000 + static_cast<std::int64_t>((x >> 3) % 10'000'000'000ULL);
    const SkipAhead s = skip_ahead(planned, period, now);
    ASSERT_EQ((s.deadline_ns - planned) % period, 0);
    ASSERT_EQ(static_cast<std::int64_t>(s.missed), (s.deadline_ns - planned) / period);
    ASSERT_GE(s.deadline_ns, now < planned ? planned : now);
    if (s.missed > 0) {
      ASSERT_LT(s.deadline_ns - now, period);
    }
  }
}

TEST(PeriodicTimer, DeadlinesAdvanceByThePeriodAndWakesAreNeverEarly) {
  PeriodicTimer t(1'000'000);  // 1 ms
  const std::int64_t first = monotonic_now_ns() + 1'000'000;
  t.start(first);
  std::int64_t previous = first - 1'000'000;
  for (int i = 0; i < 5; ++i) {
    const Wake w = t.wait();
    EXPECT_EQ((w.deadline_ns - first) % 1'000'000, 0);
    EXPECT_EQ(w.deadline_ns - previous, static_cast<std::int64_t>(w.missed + 1) * 1'000'000);
    EXPECT_GE(w.latency_ns, 0);
    EXPECT_EQ(w.latency_ns, w.wake_ns - w.deadline_ns);
    previous = w.deadline_ns;
  }
  EXPECT_EQ(t.cycles(), 5U);
  EXPECT_GE(t.max_latency_ns(), 0);
}

TEST(PeriodicTimer, AnOverrunIsCountedAndSkippedNeverCaughtUp) {
  PeriodicTimer t(1'000'000);
  t.start();
  const Wake w0 = t.wait();
  // "Work" for 3.5 periods: sleeping guarantees at least that much time passes.
  timespec work{0, 3'500'000};
  while (::nanosleep(&work, &work) == -1 && errno == EINTR) {
  }
  const std::int64_t before = monotonic_now_ns();
  const Wake w1 = t.wait();
  // The deadlines w0+1ms .. w0+3ms passed while working: at least 3 missed, and the wake serves a deadline that
  // was not yet in the past when wait() was called (no catch-up cycle for an old deadline).
  EXPECT_GE(w1.missed, 3U);
  EXPECT_GE(w1.deadline_ns, before);
  EXPECT_EQ((w1.deadline_ns - w0.deadline_ns) % 1'000'000, 0);
  EXPECT_GE(t.overruns(), 1U);
  EXPECT_GE(t.missed_deadlines(), 3U);
  const Wake w2 = t.wait();
  EXPECT_EQ(w2.deadline_ns - w1.deadline_ns, static_cast<std::int64_t>(w2.missed + 1) * 1'000'000);
}

namespace {
volatile std::sig_atomic_t g_timer_stop = 0;
extern "C" void set_timer_stop(int signo) { g_timer_stop = signo; }
extern "C" void ignore_signal(int) {}

// Sends `signo` to `target` every 20 ms until `done`: one of them lands while the target sleeps in wait().
void keep_signalling(pthread_t target, int signo, const std::atomic<bool>& done) {
  while (!done.load()) {
    (void)::pthread_kill(target, signo);
    timespec gap{0, 20'000'000};
    (void)::nanosleep(&gap, nullptr);
  }
}

void install(int signo, void (*fn)(int)) {
  struct sigaction sa {};
  sa.sa_handler = fn;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the sleep sees EINTR
  ASSERT_EQ(::sigaction(signo, &sa, nullptr), 0);
}
}  // namespace

TEST(PeriodicTimer, AStopSignalEndsTheWaitBeforeItsDeadline) {
  install(SIGUSR1, set_timer_stop);
  g_timer_stop = 0;
  PeriodicTimer t(60'000'000'000LL);  // a minute: the wake can only come from the signal
  t.start();
  std::atomic<bool> done{false};
  std::thread sender(keep_signalling, ::pthread_self(), SIGUSR1, std::cref(done));
  const Wake w = t.wait(&g_timer_stop);
  done = true;
  sender.join();
  EXPECT_TRUE(w.stopped);
  EXPECT_EQ(g_timer_stop, SIGUSR1);
  EXPECT_LT(w.wake_ns, w.deadline_ns);
  EXPECT_EQ(t.cycles(), 0U);  // nothing served, nothing counted
  EXPECT_EQ(t.overruns(), 0U);
  signal(SIGUSR1, SIG_DFL);
}

TEST(PeriodicTimer, OtherSignalsResumeTheSleepUntilTheDeadline) {
  install(SIGUSR2, ignore_signal);
  g_timer_stop = 0;
  PeriodicTimer t(200'000'000);  // 0.2 s: about ten signals arrive during the sleep
  t.start();
  std::atomic<bool> done{false};
  std::thread sender(keep_signalling, ::pthread_self(), SIGUSR2, std::cref(done));
  const Wake w = t.wait(&g_timer_stop);
  done = true;
  sender.join();
  EXPECT_FALSE(w.stopped);
  EXPECT_GE(w.wake_ns, w.deadline_ns);
  EXPECT_EQ(t.cycles(), 1U);
  signal(SIGUSR2, SIG_DFL);
}

TEST(RtSetup, TimerSlackIsSetAndReadBack) {
  const RtStatus s = set_timer_slack(1000);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(::prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0), 1000);
  const RtStatus zero = set_timer_slack(0);
  EXPECT_FALSE(zero.ok);
  EXPECT_NE(zero.message.find("at least 1 ns"), std::string::npos) << zero.message;
  EXPECT_EQ(::prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0), 1000);  // a refused call changed nothing
}

TEST(RtSetup, AffinityToAnAllowedCpuIsApplied) {
  cpu_set_t original;
  ASSERT_EQ(::pthread_getaffinity_np(::pthread_self(), sizeof(original), &original), 0);
  int cpu = 0;
  while (!CPU_ISSET(cpu, &original)) ++cpu;
  const RtStatus s = set_cpu_affinity(cpu);
  ASSERT_TRUE(s.ok) << s.message;
  cpu_set_t now;
  ASSERT_EQ(::pthread_getaffinity_np(::pthread_self(), sizeof(now), &now), 0);
  EXPECT_EQ(CPU_COUNT(&now), 1);
  EXPECT_TRUE(CPU_ISSET(cpu, &now));
  ASSERT_EQ(::pthread_setaffinity_np(::pthread_self(), sizeof(original), &original), 0);
}

TEST(RtSetup, InvalidRequestsAreRefusedWithReasons) {
  RtStatus s = set_cpu_affinity(-1);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("CPU -1"), std::string::npos) << s.message;
  s = set_cpu_affinity(CPU_SETSIZE - 1);  // far beyond this machine's CPUs
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("continuing without it"), std::string::npos) << s.message;
  s = set_fifo_priority(0);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("priority must be 1..99"), std::string::npos) << s.message;
  s = set_fifo_priority(100);
  EXPECT_FALSE(s.ok);
}

TEST(RtSetup, FifoAndMlockEitherWorkOrSayWhyNot) {
  // Whether these are permitted depends on privileges: check that the report matches what the kernel did.
  const RtStatus fifo = set_fifo_priority(10);
  int policy = -1;
  sched_param p{};
  ASSERT_EQ(::pthread_getschedparam(::pthread_self(), &policy, &p), 0);
  if (fifo.ok) {
    EXPECT_EQ(policy, SCHED_FIFO);
    EXPECT_EQ(p.sched_priority, 10);
    sched_param normal{};
    ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
  } else {
    EXPECT_NE(policy, SCHED_FIFO);
    EXPECT_NE(fifo.message.find(std::strerror(fifo.err)), std::string::npos) << fifo.message;
  }
  const RtStatus lock = lock_memory();
  if (lock.ok) {
    ::munlockall();
  } else {
    EXPECT_NE(lock.message.find("mlockall"), std::string::npos) << lock.message;
    EXPECT_NE(lock.err, 0);
  }
}
