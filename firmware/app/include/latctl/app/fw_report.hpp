// Machine-readable reports of a firmware run (the replay summary, latctl-fw's exit statistics): their JSON layout
// and the parts both reports share (modes, fault bits, RX and TX counts). Host side.
#pragma once

#include <cstdint>
#include <string>

#include "latctl/app/fw_cycle.hpp"
#include "latctl/config/json_writer.hpp"

namespace latctl::app {

// Name of bit b (0..15) of core::Outputs::fault_bits, as in docs/controller.md.
[[nodiscard]] const char* fault_bit_name(unsigned bit) noexcept;

// A writer in the layout of every firmware-run report (the replay summary, latctl-fw's statistics, the corpus
// reports built from them): one line, numbers as the shortest text that reads back as the same double (exact, and
// the same on every platform), keys in the order written (so reports are byte-stable).
[[nodiscard]] config::JsonWriter report_writer();

// Each writes one object as the next value of `w`.
// {"OFF": s, "STANDBY": s, ...}: seconds in each mode at period_ns per cycle.
void write_time_in_mode(config::JsonWriter& w, const CycleCounters& c, std::int64_t period_ns);
// {"speed_invalid": cycles, ...}: only the bits that were set at least once.
void write_faults_seen(config::JsonWriter& w, const CycleCounters& c);
// {"truncated": n, ...}: the rejection classes with a non-zero count.
void write_rejections(config::JsonWriter& w, const RxChecker& rx);
// {"0x100": {"accepted": n, "rejected": n, "timeouts": n, "e2e_failure_onsets": n}, ...} keyed by CAN id
void write_per_message(config::JsonWriter& w, const RxChecker& rx, const Port& port);
// {"frames": n, "interventions": n, "by_reason": {"angle": n, "rate": n, "request_mode": n, "request_fault": n,
// "counter": n, "checksum": n, "torque": n, "measured": n}, "last_reason": "none"}: the TX guard's counts, every reason
// always present (the names are stable: fleet tools count them).
void write_tx_guard(config::JsonWriter& w, const TxGuardStats& g);

}  // namespace latctl::app
