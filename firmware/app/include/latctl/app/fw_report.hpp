// Machine-readable reports of a firmware run (the replay summary, latctl-fw's exit statistics): a minimal JSON
// object writer and the parts both reports share (modes, fault bits, RX and TX counts). Host side.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "latctl/app/fw_cycle.hpp"

namespace latctl::app {

// Name of bit b (0..15) of core::Outputs::fault_bits, as in docs/controller.md.
[[nodiscard]] const char* fault_bit_name(unsigned bit) noexcept;

// Builds one JSON object, keys in insertion order (so reports are byte-stable).
class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::uint64_t v);
  JsonObject& add(std::string_view key, std::int64_t v);
  JsonObject& add(std::string_view key, int v) { return add(key, static_cast<std::int64_t>(v)); }
  JsonObject& add(std::string_view key, double v);  // non-finite -> null
  JsonObject& add(std::string_view key, bool v);
  JsonObject& add(std::string_view key, std::string_view v);
  JsonObject& add(std::string_view key, const char* v) { return add(key, std::string_view(v)); }
  JsonObject& add_raw(std::string_view key, const std::string& json);  // an already-encoded value
  JsonObject& add(std::string_view key, const JsonObject& v) { return add_raw(key, v.str()); }
  [[nodiscard]] std::string str() const { return "{" + body_ + "}"; }

 private:
  void key(std::string_view k);
  std::string body_;
};

[[nodiscard]] std::string json_string(std::string_view s);

// {"OFF": s, "STANDBY": s, ...}: seconds in each mode at period_ns per cycle.
[[nodiscard]] JsonObject time_in_mode_json(const CycleCounters& c, std::int64_t period_ns);
// {"speed_invalid": cycles, ...}: only the bits that were set at least once.
[[nodiscard]] JsonObject faults_seen_json(const CycleCounters& c);
// {"truncated": n, ...}: the rejection classes with a non-zero count.
[[nodiscard]] JsonObject rejections_json(const RxChecker& rx);
// {"0x100": {"accepted": n, "rejected": n, "timeouts": n, "e2e_failure_onsets": n}, ...} keyed by CAN id
[[nodiscard]] JsonObject per_message_json(const RxChecker& rx, const Port& port);
// {"frames": n, "interventions": n, "by_reason": {"angle": n, "rate": n, "request_mode": n, "request_fault": n,
// "counter": n, "checksum": n}, "last_reason": "none"}: the TX guard's counts, every reason always present (the
// names are stable: fleet tools count them).
[[nodiscard]] JsonObject tx_guard_json(const TxGuardStats& g);

}  // namespace latctl::app
