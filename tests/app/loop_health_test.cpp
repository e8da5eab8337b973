// LoopHealth (when latctl-fw feeds the service watchdog) and the service status line, on hand-timed sequences:
// the window boundary, bursts, expiry, the bus-fault limit, both reasons at once; and neither allocates.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "latctl/app/loop_health.hpp"
#include "support/alloc_counter.hpp"

using latctl::app::format_service_status;
using latctl::app::LoopHealth;
using latctl::app::ServiceState;
using latctl::app::WatchdogParams;
namespace app = latctl::app;

namespace {

constexpr std::int64_t kMs = 1'000'000;

LoopHealth make(double window_s, std::uint32_t max_missed, double bus_fault_s) {
  LoopHealth h;
  EXPECT_TRUE(h.configure(WatchdogParams{window_s, max_missed, bus_fault_s}));
  return h;
}

std::string status(const ServiceState& s, const WatchdogParams& p) {
  char buf[201];
  format_service_status(buf, sizeof buf, s, p);
  return buf;
}

}  // namespace

TEST(LoopHealth, AtMostTheAllowedMissesInTheWindowIsHealthy) {
  LoopHealth h = make(1.0, 3, 5.0);
  h.update(0, 0, true);
  EXPECT_TRUE(h.healthy());
  // Three single misses at 100, 200, 300 ms: exactly the allowance.
  for (int k = 1; k <= 3; ++k) h.update(k * 100 * kMs, 1, true);
  EXPECT_TRUE(h.healthy());
  EXPECT_EQ(h.missed_in_window(), 3u);
  // The fourth within the same second is one too many.
  h.update(400 * kMs, 1, true);
  EXPECT_FALSE(h.healthy());
  EXPECT_EQ(h.reasons(), app::kDeadlinesMissed);
  EXPECT_EQ(h.unhealthy_episodes(), 1u);
}

TEST(LoopHealth, MissesLeaveTheWindowAfterWindowSeconds) {
  LoopHealth h = make(1.0, 3, 5.0);
  for (int k = 1; k <= 4; ++k) h.update(k * 100 * kMs, 1, true);  // misses at 100..400 ms
  ASSERT_FALSE(h.healthy());
  // At 1100 ms the miss at 100 ms is exactly one window old: it has left (the window is (now - 1 s, now]).
  h.update(1100 * kMs, 0, true);
  EXPECT_TRUE(h.healthy());
  EXPECT_EQ(h.missed_in_window(), 3u);
  h.update(1400 * kMs, 0, true);
  EXPECT_EQ(h.missed_in_window(), 0u);
  EXPECT_EQ(h.unhealthy_cycles(), 1u);  // only the cycle at 400 ms
}

TEST(LoopHealth, ABurstCountsEveryDeadlineItSkipped) {
  LoopHealth h = make(0.5, 10, 5.0);
  h.update(0, 0, true);
  // A stall of 300 ms: the timer skips 30 deadlines at once.
  h.update(300 * kMs, 30, true);
  EXPECT_FALSE(h.healthy());
  EXPECT_EQ(h.missed_in_window(), 11u);  // kept up to the allowance + 1: all the verdict needs
  h.update(790 * kMs, 0, true);
  EXPECT_FALSE(h.healthy());  // still inside 0.5 s of the stall
  h.update(800 * kMs, 0, true);
  EXPECT_TRUE(h.healthy());
  // A second burst is a second episode.
  h.update(900 * kMs, 12, true);
  EXPECT_FALSE(h.healthy());
  EXPECT_EQ(h.unhealthy_episodes(), 2u);
}

TEST(LoopHealth, ZeroAllowanceMeansAnyMissIsUnhealthy) {
  LoopHealth h = make(0.1, 0, 5.0);
  h.update(10 * kMs, 1, true);
  EXPECT_FALSE(h.healthy());
  h.update(110 * kMs, 0, true);
  EXPECT_TRUE(h.healthy());
}

TEST(LoopHealth, TheBusMayFailForAtMostBusFaultSeconds) {
  LoopHealth h = make(1.0, 10, 0.5);
  h.update(0, 0, true);
  h.update(1000 * kMs, 0, false);  // first cycle that cannot transmit
  EXPECT_TRUE(h.healthy());
  EXPECT_EQ(h.bus_fault_ns(), 0);
  h.update(1500 * kMs, 0, false);  // exactly the limit: still allowed
  EXPECT_TRUE(h.healthy());
  EXPECT_EQ(h.bus_fault_ns(), 500 * kMs);
  h.update(1510 * kMs, 0, false);
  EXPECT_FALSE(h.healthy());
  EXPECT_EQ(h.reasons(), app::kBusFaulted);
  // Recovery clears it at once, and a new fault starts a new clock.
  h.update(1520 * kMs, 0, true);
  EXPECT_TRUE(h.healthy());
  EXPECT_EQ(h.bus_fault_ns(), 0);
  h.update(1530 * kMs, 0, false);
  h.update(2000 * kMs, 0, false);
  EXPECT_TRUE(h.healthy());
}

TEST(LoopHealth, BothReasonsAtOnce) {
  LoopHealth h = make(1.0, 1, 0.1);
  h.update(0, 0, false);
  h.update(200 * kMs, 5, false);
  EXPECT_EQ(h.reasons(), app::kDeadlinesMissed | app::kBusFaulted);
}

TEST(LoopHealth, ConfigureRefusesValuesOutsideTheLoadersRanges) {
  LoopHealth h;
  EXPECT_FALSE(h.configure({0.0, 10, 5.0}));
  EXPECT_FALSE(h.configure({61.0, 10, 5.0}));
  EXPECT_FALSE(h.configure({1.0, app::kMaxMissedDeadlinesLimit + 1, 5.0}));
  EXPECT_FALSE(h.configure({1.0, 10, 0.001}));
  EXPECT_FALSE(h.configure({1.0, 10, 3601.0}));
  EXPECT_TRUE(h.configure({60.0, app::kMaxMissedDeadlinesLimit, 3600.0}));
}

TEST(ServiceStatus, SaysModeBusAndWhyTheWatchdogIsNotFed) {
  const WatchdogParams p{1.0, 10, 5.0};
  EXPECT_EQ(status({"ACTIVE", "ok", app::kHealthy, 0}, p), "mode ACTIVE, bus ok");
  EXPECT_EQ(status({"STANDBY", "interface-down", app::kHealthy, 1234 * kMs}, p),
            "mode STANDBY, bus interface-down for 1234 ms");
  EXPECT_EQ(status({"FAULT", "bus-off", app::kBusFaulted, 5200 * kMs}, p),
            "mode FAULT, bus bus-off for 5200 ms; UNHEALTHY: bus unable to transmit for more than 5000 ms, watchdog "
            "not fed");
  EXPECT_EQ(status({"OFF", "ok", app::kDeadlinesMissed, 0}, WatchdogParams{0.5, 3, 5.0}),
            "mode OFF, bus ok; UNHEALTHY: more than 3 deadlines missed in 500 ms, watchdog not fed");
  char tiny[12];
  format_service_status(tiny, sizeof tiny, {"RAMP_OUT", "ok", app::kHealthy, 0}, p);
  EXPECT_EQ(std::string(tiny), "mode RAMP_O");  // cut, still terminated
}

TEST(LoopHealth, UpdateAndStatusAllocateNothing) {
  LoopHealth h = make(1.0, 1000, 5.0);
  char buf[201];
  const std::size_t before = latctl::test::allocation_count();
  for (int k = 0; k < 5000; ++k) {
    h.update(k * 10 * kMs, static_cast<std::uint64_t>(k % 7 == 0), k % 3 != 0);
    format_service_status(buf, sizeof buf, {"ACTIVE", "ok", h.reasons(), h.bus_fault_ns()}, h.params());
  }
  EXPECT_EQ(latctl::test::allocation_count() - before, 0u);
}
