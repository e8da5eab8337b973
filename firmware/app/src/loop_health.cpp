// The watchdog's health verdict and the service status line.
#include "latctl/app/loop_health.hpp"

#include <cmath>
#include <cstdio>

namespace latctl::app {

bool LoopHealth::configure(const WatchdogParams& p) noexcept {
  *this = LoopHealth{};
  if (!(p.window_s >= 0.01 && p.window_s <= 60.0) || p.max_missed_deadlines > kMaxMissedDeadlinesLimit ||
      !(p.bus_fault_s >= 0.01 && p.bus_fault_s <= 3600.0)) {
    return false;
  }
  params_ = p;
  window_ns_ = static_cast<std::int64_t>(std::llround(p.window_s * 1e9));
  bus_fault_limit_ns_ = static_cast<std::int64_t>(std::llround(p.bus_fault_s * 1e9));
  return true;
}

void LoopHealth::push_miss(std::int64_t t) noexcept {
  const std::size_t cap = params_.max_missed_deadlines + 1U;
  if (count_ == cap) {  // full: drop the oldest (it would expire before any kept one)
    tail_ = (tail_ + 1) % cap;
    --count_;
  }
  misses_[(tail_ + count_) % cap] = t;
  ++count_;
}

void LoopHealth::update(std::int64_t now_ns, std::uint64_t missed, bool bus_can_transmit) noexcept {
  const std::size_t cap = params_.max_missed_deadlines + 1U;
  // Expire misses that left the window, then record this cycle's (bounded: the verdict needs at most cap).
  while (count_ > 0 && misses_[tail_] <= now_ns - window_ns_) {
    tail_ = (tail_ + 1) % cap;
    --count_;
  }
  for (std::uint64_t i = 0; i < missed && i < cap; ++i) push_miss(now_ns);

  if (bus_can_transmit) {
    bus_fault_since_ns_ = -1;
    bus_fault_ns_ = 0;
  } else {
    if (bus_fault_since_ns_ < 0) bus_fault_since_ns_ = now_ns;
    bus_fault_ns_ = now_ns - bus_fault_since_ns_;
  }

  std::uint8_t r = kHealthy;
  if (count_ > params_.max_missed_deadlines) r |= kDeadlinesMissed;
  if (bus_fault_since_ns_ >= 0 && bus_fault_ns_ > bus_fault_limit_ns_) r |= kBusFaulted;
  if (r != kHealthy) {
    ++unhealthy_cycles_;
    if (reasons_ == kHealthy) ++episodes_;
  }
  reasons_ = r;
}

void format_service_status(char* out, std::size_t size, const ServiceState& st, const WatchdogParams& params) noexcept {
  if (out == nullptr || size == 0) return;
  const long long fault_ms = static_cast<long long>(st.bus_fault_ns / 1'000'000);
  const long long window_ms = std::llround(params.window_s * 1e3);
  const long long bus_limit_ms = std::llround(params.bus_fault_s * 1e3);
  int n = 0;
  if (st.bus_fault_ns > 0) {
    n = std::snprintf(out, size, "mode %s, bus %s for %lld ms", st.mode, st.bus, fault_ms);
  } else {
    n = std::snprintf(out, size, "mode %s, bus %s", st.mode, st.bus);
  }
  if (n < 0 || static_cast<std::size_t>(n) >= size || st.reasons == kHealthy) return;
  const std::size_t used = static_cast<std::size_t>(n);
  char deadlines[96] = "";
  char bus[80] = "";
  if ((st.reasons & kDeadlinesMissed) != 0) {
    (void)std::snprintf(deadlines, sizeof deadlines, " more than %u deadlines missed in %lld ms,",
                        params.max_missed_deadlines, window_ms);
  }
  if ((st.reasons & kBusFaulted) != 0) {
    (void)std::snprintf(bus, sizeof bus, " bus unable to transmit for more than %lld ms,", bus_limit_ms);
  }
  (void)std::snprintf(out + used, size - used, "; UNHEALTHY:%s%s watchdog not fed", deadlines, bus);
}

}  // namespace latctl::app
