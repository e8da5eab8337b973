// latctl-fw and the service manager (systemd, Type=notify): what it tells systemd, and when.
//   READY=1     sent by the main thread once start-up has validated everything, the bus is open and active and
//               the real-time set-up is done, right before the first cycle;
//   WATCHDOG=1  every quarter of WatchdogSec=, only if the loop has completed a cycle since the previous ping and
//               LoopHealth calls it healthy: a loop that stops, stalls or turns unhealthy lets the watchdog expire;
//   STATUS=     "mode ACTIVE, bus ok" (format_service_status), when the mode, the bus state or the health changes,
//               at most every 100 ms;
//   STOPPING=1  when the loop has ended (SIGTERM/SIGINT or --duration), right after the release frame went out.
// The safety actions never wait for the manager: the release frame goes out before the helper is stopped.
//
// The loop itself makes no call to the service manager: sd_notify(3) is a blocking sendmsg() on a datagram socket
// whose queue holds net.unix.max_dgram_qlen (10 by default) messages, so a busy PID 1 could stall the 100 Hz loop.
// The loop publishes its heartbeat and state in atomics (publish(): a few stores, real-time safe); a
// hal::HelperThread at normal priority reads them and talks to systemd. Without NOTIFY_SOCKET no thread is
// started and nothing is sent.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "latctl/app/loop_health.hpp"
#include "latctl/hal/helper_thread.hpp"
#include "latctl/hal/service_notify.hpp"

namespace latctl::app::fw {

struct ServiceReport {
  bool notify = false;  // NOTIFY_SOCKET was set
  std::int64_t watchdog_timeout_ns = 0;
  std::int64_t ping_interval_ns = 0;
  std::uint64_t watchdog_pings = 0;
  std::uint64_t status_updates = 0;
  std::uint64_t notify_failures = 0;
};

class ServiceLink {
 public:
  ServiceLink(hal::ServiceNotifier& notifier, const WatchdogParams& params) noexcept;

  // Start-up, before the real-time set-up (the helper keeps the default scheduling and CPU set). False, with the
  // reason in `error`, when the helper thread cannot be created.
  bool start(std::string& error);
  // Main thread, after start-up and right before the loop: READY=1 with the first status; the helper begins.
  void ready(const ServiceState& state) noexcept;
  // From the loop, every cycle: real-time safe.
  void publish(const ServiceState& state) noexcept;
  // After the loop: stops the helper, then STOPPING=1 with `why` as the status. If the helper is stuck in a call
  // to the manager (its socket queue is full: PID 1 does not read) it is given 200 ms, then left behind and no
  // STOPPING=1 is sent, so that shutdown never waits on the manager; stuck() then says so, and the owner must keep
  // this object alive (the helper still uses it) until the process exits.
  void stopping(const char* why) noexcept;
  [[nodiscard]] bool stuck() const noexcept { return stuck_; }

  [[nodiscard]] ServiceReport report() const noexcept;

 private:
  static void tick_entry(void* self) noexcept;
  void tick() noexcept;
  [[nodiscard]] ServiceState load_state() const noexcept;

  hal::ServiceNotifier& notifier_;
  WatchdogParams params_;
  std::int64_t ping_interval_ns_ = 0;  // 0: the manager asked for no watchdog
  hal::HelperThread helper_;
  std::atomic<bool> go_{false};
  // Written by the loop, read by the helper.
  std::atomic<std::uint64_t> heartbeat_{0};
  std::atomic<const char*> mode_{"OFF"};
  std::atomic<const char*> bus_{"ok"};
  std::atomic<std::uint8_t> reasons_{kHealthy};
  std::atomic<std::int64_t> bus_fault_ns_{0};
  // The helper's own state (read by the main thread only after the helper was stopped).
  std::uint64_t last_beat_ = 0;
  std::int64_t last_ping_ns_ = 0;
  std::int64_t last_status_ns_ = 0;
  ServiceState sent_{};
  std::uint64_t pings_ = 0;
  std::uint64_t statuses_ = 0;
  bool stuck_ = false;
};

}  // namespace latctl::app::fw
