// The service manager's notification protocol (sd_notify(3), through libsystemd): readiness, the watchdog
// keep-alive, the one-line status and the stopping notice. systemd hands a Type=notify service the socket in
// NOTIFY_SOCKET and, with WatchdogSec=, the deadline in WATCHDOG_USEC / WATCHDOG_PID. Without NOTIFY_SOCKET (a
// shell, a test, another supervisor) the notifier is disabled and every call returns at once without a syscall,
// so the program behaves exactly as it does without this class.
//
// Real-time contract: ready(), watchdog(), status() and stopping() are noexcept and allocate nothing (the message
// is composed in a fixed buffer; libsystemd sends it as one datagram: socket, sendmsg, close). Call them at a low
// rate (on a change, or a few times per watchdog interval), never every cycle.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace latctl::hal {

class ServiceNotifier {
 public:
  // Longest STATUS= text kept; longer texts are cut there.
  static constexpr std::size_t kMaxStatus = 200;

  // Reads the environment once (not real-time).
  ServiceNotifier() noexcept;

  // True when a service manager listens (NOTIFY_SOCKET is set).
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  // The watchdog deadline the manager asked for, in ns; 0 when it asked for none (or for another process).
  [[nodiscard]] std::int64_t watchdog_timeout_ns() const noexcept { return watchdog_ns_; }

  // "READY=1" with a status line: start-up has finished and the service does its job.
  bool ready(const char* status) noexcept;
  // "WATCHDOG=1", with a status line when `status` is not null.
  bool watchdog(const char* status = nullptr) noexcept;
  // "STATUS=...".
  bool status(const char* status) noexcept;
  // "STOPPING=1" with a status line: the service is shutting down on its own or on a signal.
  bool stopping(const char* status) noexcept;

  // Messages the manager's socket did not take (each one failed sd_notify call), and the last errno.
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_; }
  [[nodiscard]] int last_error() const noexcept { return last_error_; }
  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_; }

 private:
  bool send(const char* head, const char* status) noexcept;

  bool enabled_ = false;
  std::int64_t watchdog_ns_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t failures_ = 0;
  int last_error_ = 0;
  // "STOPPING=1\nSTATUS=" + the status text + NUL.
  std::array<char, 32 + kMaxStatus> buffer_{};
};

}  // namespace latctl::hal
