// What "the loop is healthy" means for the service watchdog: latctl-fw feeds systemd's watchdog (WATCHDOG=1) only
// while both hold:
//   - deadlines: at most max_missed_deadlines of the 100 Hz deadlines were skipped within the last window_s;
//   - bus: the bus has not been unable to transmit (bus-off, interface down, fault) for longer than bus_fault_s.
// A loop that stops running (stalled, stopped, deadlocked) feeds nothing at all. When the loop is unhealthy, systemd
// kills the service after WatchdogSec= and restarts it (docs/deploy.md). Pure logic on passed-in time; real-time
// safe: noexcept, no heap (the window is a fixed ring of miss times).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace latctl::app {

// The [watchdog] section of the firmware file (docs/firmware.md lists the keys, defaults and ranges).
struct WatchdogParams {
  double window_s = 1.0;                    // deadlines are judged over this much of the recent past
  std::uint32_t max_missed_deadlines = 10;  // more skipped deadlines than this within window_s: unhealthy
  double bus_fault_s = 5.0;                 // the bus may be unable to transmit for at most this long
};

inline constexpr std::uint32_t kMaxMissedDeadlinesLimit = 1000;

// Why the loop is unhealthy (bits).
enum UnhealthyReason : std::uint8_t {
  kHealthy = 0,
  kDeadlinesMissed = 1U << 0,
  kBusFaulted = 1U << 1,
};

class LoopHealth {
 public:
  // Not real-time: sets the parameters and clears the history. Returns false (and keeps the defaults) when a
  // parameter is outside the ranges the configuration loader enforces.
  bool configure(const WatchdogParams& params) noexcept;

  // One cycle at now_ns (monotonic): `missed` deadlines the timer skipped before it, and whether the bus could
  // transmit at the end of it.
  void update(std::int64_t now_ns, std::uint64_t missed, bool bus_can_transmit) noexcept;

  [[nodiscard]] bool healthy() const noexcept { return reasons_ == kHealthy; }
  [[nodiscard]] std::uint8_t reasons() const noexcept { return reasons_; }
  // Skipped deadlines within the window ending at the last update (counted up to max_missed_deadlines + 1).
  [[nodiscard]] std::uint32_t missed_in_window() const noexcept { return static_cast<std::uint32_t>(count_); }
  // How long the bus has been unable to transmit at the last update; 0 while it can.
  [[nodiscard]] std::int64_t bus_fault_ns() const noexcept { return bus_fault_ns_; }
  [[nodiscard]] const WatchdogParams& params() const noexcept { return params_; }
  // Cycles spent unhealthy, and how many times the loop became unhealthy.
  [[nodiscard]] std::uint64_t unhealthy_cycles() const noexcept { return unhealthy_cycles_; }
  [[nodiscard]] std::uint64_t unhealthy_episodes() const noexcept { return episodes_; }

 private:
  void push_miss(std::int64_t t) noexcept;

  WatchdogParams params_{};
  std::int64_t window_ns_ = 1'000'000'000;
  std::int64_t bus_fault_limit_ns_ = 5'000'000'000;
  // Times of the most recent misses, oldest at tail_; at most max_missed_deadlines + 1 are kept, which is all the
  // verdict needs: once that many are inside the window the loop is unhealthy, and older ones expire first.
  std::array<std::int64_t, kMaxMissedDeadlinesLimit + 1> misses_{};
  std::size_t tail_ = 0;
  std::size_t count_ = 0;
  std::int64_t bus_fault_since_ns_ = -1;  // -1: the bus can transmit
  std::int64_t bus_fault_ns_ = 0;
  std::uint8_t reasons_ = kHealthy;
  std::uint64_t unhealthy_cycles_ = 0;
  std::uint64_t episodes_ = 0;
};

// What the service's status line says, as plain values (so that a thread other than the loop's can format it).
struct ServiceState {
  const char* mode = "OFF";  // static storage (core::to_string)
  const char* bus = "ok";    // static storage (hal::to_string)
  std::uint8_t reasons = kHealthy;
  std::int64_t bus_fault_ns = 0;
  [[nodiscard]] bool operator==(const ServiceState&) const = default;
};

// The service's one-line status (systemd's STATUS=, shown by `systemctl status`): the mode, the bus state and,
// when unhealthy, why the watchdog is no longer fed. Writes at most `size` bytes including the NUL; allocates
// nothing. Examples: "mode ACTIVE, bus ok"; "mode FAULT, bus bus-off for 5200 ms; UNHEALTHY: bus unable to
// transmit for more than 5000 ms, watchdog not fed".
void format_service_status(char* out, std::size_t size, const ServiceState& state,
                           const WatchdogParams& params) noexcept;

}  // namespace latctl::app
