// latctl-fw's notifications to the service manager (see service_link.hpp).
#include "service_link.hpp"

#include <algorithm>
#include <array>

#include "latctl/hal/clock.hpp"

namespace latctl::app::fw {

namespace {
constexpr std::int64_t kStatusMinIntervalNs = 100'000'000;
constexpr std::int64_t kIdleTickNs = 50'000'000;  // the helper's period when no watchdog is asked for
}  // namespace

ServiceLink::ServiceLink(hal::ServiceNotifier& notifier, const WatchdogParams& params) noexcept
    : notifier_(notifier), params_(params) {
  if (notifier_.watchdog_timeout_ns() > 0) {
    // A quarter of the timeout: up to three pings may be late before systemd acts. Never faster than a cycle.
    ping_interval_ns_ = std::max<std::int64_t>(10'000'000, notifier_.watchdog_timeout_ns() / 4);
  }
}

bool ServiceLink::start(std::string& error) {
  if (!notifier_.enabled()) return true;
  const std::int64_t period = ping_interval_ns_ > 0 ? std::min(ping_interval_ns_ / 2, kIdleTickNs) : kIdleTickNs;
  return helper_.start("latctl-notify", period, &ServiceLink::tick_entry, this, error);
}

void ServiceLink::publish(const ServiceState& s) noexcept {
  mode_.store(s.mode, std::memory_order_relaxed);
  bus_.store(s.bus, std::memory_order_relaxed);
  reasons_.store(s.reasons, std::memory_order_relaxed);
  bus_fault_ns_.store(s.bus_fault_ns, std::memory_order_relaxed);
  heartbeat_.fetch_add(1, std::memory_order_release);
}

ServiceState ServiceLink::load_state() const noexcept {
  ServiceState s;
  s.mode = mode_.load(std::memory_order_relaxed);
  s.bus = bus_.load(std::memory_order_relaxed);
  s.reasons = reasons_.load(std::memory_order_relaxed);
  s.bus_fault_ns = bus_fault_ns_.load(std::memory_order_relaxed);
  return s;
}

void ServiceLink::ready(const ServiceState& s) noexcept {
  if (!notifier_.enabled()) return;
  std::array<char, hal::ServiceNotifier::kMaxStatus + 1> text{};
  format_service_status(text.data(), text.size(), s, params_);
  (void)notifier_.ready(text.data());
  ++statuses_;
  sent_ = s;
  sent_.bus_fault_ns = 0;
  last_ping_ns_ = last_status_ns_ = hal::monotonic_now_ns();  // READY=1 arms systemd's watchdog
  last_beat_ = heartbeat_.load(std::memory_order_acquire);
  go_.store(true, std::memory_order_release);  // from here on only the helper uses the notifier
}

void ServiceLink::tick_entry(void* self) noexcept { static_cast<ServiceLink*>(self)->tick(); }

void ServiceLink::tick() noexcept {
  if (!go_.load(std::memory_order_acquire)) return;
  const std::int64_t now = hal::monotonic_now_ns();
  const std::uint64_t beat = heartbeat_.load(std::memory_order_acquire);
  const ServiceState st = load_state();
  // The fault duration is in the text, but its growing is no reason to resend the text.
  ServiceState key = st;
  key.bus_fault_ns = 0;
  const bool status_due = !(key == sent_) && now - last_status_ns_ >= kStatusMinIntervalNs;
  const bool ping_due =
      ping_interval_ns_ > 0 && beat != last_beat_ && st.reasons == kHealthy && now - last_ping_ns_ >= ping_interval_ns_;
  std::array<char, hal::ServiceNotifier::kMaxStatus + 1> text{};
  const char* status = nullptr;
  if (status_due) {
    format_service_status(text.data(), text.size(), st, params_);
    status = text.data();
    sent_ = key;
    last_status_ns_ = now;
    ++statuses_;
  }
  if (ping_due) {
    (void)notifier_.watchdog(status);
    last_ping_ns_ = now;
    last_beat_ = beat;
    ++pings_;
  } else if (status != nullptr) {
    (void)notifier_.status(status);
  }
}

void ServiceLink::stopping(const char* why) noexcept {
  if (!helper_.stop(200'000'000)) {
    stuck_ = true;
    return;
  }
  if (!notifier_.enabled()) return;
  (void)notifier_.stopping(why);
  ++statuses_;
}

ServiceReport ServiceLink::report() const noexcept {
  ServiceReport r;
  r.notify = notifier_.enabled();
  r.watchdog_timeout_ns = notifier_.watchdog_timeout_ns();
  r.ping_interval_ns = ping_interval_ns_;
  r.watchdog_pings = pings_;
  r.status_updates = statuses_;
  r.notify_failures = notifier_.failures();
  return r;
}

}  // namespace latctl::app::fw
