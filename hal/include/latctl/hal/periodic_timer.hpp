// The fixed-rate loop clock: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME), next += period.
// When a cycle overruns, the overrun is counted and the schedule skips ahead to the next deadline that is not in
// the past, on the original grid: the loop never runs a burst of catch-up cycles. Each wake reports its latency
// (actual wake time - deadline).
#pragma once

#include <csignal>
#include <cstdint>

namespace latctl::hal {

struct SkipAhead {
  std::int64_t deadline_ns = 0;  // the first deadline on the grid that is >= now
  std::uint64_t missed = 0;      // deadlines skipped (0: on time)
};

// Pure: the deadline to sleep until, given the planned one, the period and the time now. Deadlines stay on the
// grid planned + k * period. A planned deadline equal to now is on time. Requires period_ns > 0.
[[nodiscard]] constexpr SkipAhead skip_ahead(std::int64_t planned_ns, std::int64_t period_ns,
                                             std::int64_t now_ns) noexcept {
  if (planned_ns >= now_ns || period_ns <= 0) return {planned_ns, 0};
  const std::int64_t late = now_ns - planned_ns;
  const auto missed = static_cast<std::uint64_t>((late + period_ns - 1) / period_ns);  // ceil(late / period)
  return {planned_ns + static_cast<std::int64_t>(missed) * period_ns, missed};
}

struct Wake {
  std::int64_t deadline_ns = 0;  // the deadline this wake served
  std::int64_t wake_ns = 0;      // CLOCK_MONOTONIC when clock_nanosleep returned
  std::int64_t latency_ns = 0;   // wake_ns - deadline_ns (>= 0: an absolute sleep never returns early)
  std::uint64_t missed = 0;      // deadlines skipped because the previous cycle overran
  bool stopped = false;          // the sleep was interrupted by a signal that set *stop: no deadline was served
};

class PeriodicTimer {
 public:
  explicit PeriodicTimer(std::int64_t period_ns) noexcept;

  // First deadline = first_deadline_ns, or one period from now when negative.
  void start(std::int64_t first_deadline_ns = -1) noexcept;
  // Sleeps until the next deadline (skipping ahead first if it has already passed). Real-time safe. A signal that
  // interrupts the sleep resumes it, unless `stop` is given and the handler set *stop != 0: then it returns at once
  // with Wake::stopped (the deadline stays planned, nothing is counted), so a stop signal ends the loop within the
  // signal's delivery, never after the remaining period plus the timer slack.
  Wake wait(const volatile std::sig_atomic_t* stop = nullptr) noexcept;

  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] std::int64_t next_deadline_ns() const noexcept { return next_ns_; }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }        // cycles that overran
  [[nodiscard]] std::uint64_t missed_deadlines() const noexcept { return missed_; }  // deadlines skipped
  [[nodiscard]] std::int64_t max_latency_ns() const noexcept { return max_latency_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  std::uint64_t cycles_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t missed_ = 0;
  std::int64_t max_latency_ns_ = 0;
};

}  // namespace latctl::hal
