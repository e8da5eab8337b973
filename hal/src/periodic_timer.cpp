// Absolute-deadline periodic timer on CLOCK_MONOTONIC.
#include "latctl/hal/periodic_timer.hpp"

#include <time.h>

#include <cerrno>

#include "latctl/hal/clock.hpp"

namespace latctl::hal {

PeriodicTimer::PeriodicTimer(std::int64_t period_ns) noexcept : period_ns_(period_ns > 0 ? period_ns : 1) {}

void PeriodicTimer::start(std::int64_t first_deadline_ns) noexcept {
  next_ns_ = first_deadline_ns >= 0 ? first_deadline_ns : monotonic_now_ns() + period_ns_;
  cycles_ = overruns_ = missed_ = 0;
  max_latency_ns_ = 0;
}

Wake PeriodicTimer::wait(const volatile std::sig_atomic_t* stop) noexcept {
  Wake w;
  const SkipAhead s = skip_ahead(next_ns_, period_ns_, monotonic_now_ns());
  w.missed = s.missed;
  w.deadline_ns = s.deadline_ns;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(s.deadline_ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(s.deadline_ns % 1'000'000'000LL);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (stop != nullptr && *stop != 0) {
      w.stopped = true;
      w.wake_ns = monotonic_now_ns();
      return w;
    }
  }
  if (s.missed > 0) {
    ++overruns_;
    missed_ += s.missed;
  }
  w.wake_ns = monotonic_now_ns();
  w.latency_ns = w.wake_ns - w.deadline_ns;
  if (w.latency_ns > max_latency_ns_) max_latency_ns_ = w.latency_ns;
  next_ns_ = s.deadline_ns + period_ns_;
  ++cycles_;
  return w;
}

}  // namespace latctl::hal
