// sd_notify(3) for a Type=notify service: the one place latctl talks to the service manager.
#include "latctl/hal/service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <cstring>

namespace latctl::hal {

ServiceNotifier::ServiceNotifier() noexcept {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && *socket != '\0';
  std::uint64_t usec = 0;
  // > 0 only when WATCHDOG_USEC is set and WATCHDOG_PID (if set) is this process.
  if (enabled_ && ::sd_watchdog_enabled(0, &usec) > 0 && usec > 0 && usec < (1ULL << 62) / 1000) {
    watchdog_ns_ = static_cast<std::int64_t>(usec * 1000);
  }
}

bool ServiceNotifier::send(const char* head, const char* status) noexcept {
  if (!enabled_) return false;
  std::size_t n = std::strlen(head);
  std::memcpy(buffer_.data(), head, n);
  if (status != nullptr) {
    constexpr char kKey[] = "STATUS=";
    if (n > 0) buffer_[n++] = '\n';
    std::memcpy(buffer_.data() + n, kKey, sizeof kKey - 1);
    n += sizeof kKey - 1;
    // One line: a newline in the text would start another assignment (STATUS=x\nREADY=1).
    for (std::size_t i = 0; i < kMaxStatus && status[i] != '\0'; ++i) {
      const char c = status[i];
      buffer_[n++] = (c == '\n' || c == '\r') ? ' ' : c;
    }
  }
  buffer_[n] = '\0';
  const int rc = ::sd_notify(0, buffer_.data());
  if (rc > 0) {
    ++sent_;
    return true;
  }
  ++failures_;
  last_error_ = rc < 0 ? -rc : 0;
  return false;
}

bool ServiceNotifier::ready(const char* status) noexcept { return send("READY=1", status); }
bool ServiceNotifier::watchdog(const char* status) noexcept { return send("WATCHDOG=1", status); }
bool ServiceNotifier::status(const char* status) noexcept { return send("", status); }
bool ServiceNotifier::stopping(const char* status) noexcept { return send("STOPPING=1", status); }

}  // namespace latctl::hal
