// The transmit side: STEERING_COMMAND (E2E counter + CRC) and LATCTL_STATUS from one cycle's outputs, through the
// generated latctl.dbc wrappers. This is the last stage before the bus: a command that cannot be represented
// exactly (non-finite, or saturated by the DBC range) goes out with the request bit off.
// Real-time safe: noexcept, no heap.
#pragma once

#include <cstdint>

#include "latctl/app/tx_guard.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/hal/can_frame.hpp"

namespace latctl::app {

// What the loop knows about itself, carried by LATCTL_STATUS.
struct LoopReport {
  std::uint64_t overruns = 0;              // cycles that missed their deadline since start
  std::int64_t max_wakeup_latency_ns = 0;  // worst wake-up latency since start
};

struct TxEncodeStats {
  std::uint64_t steering_commands = 0;
  std::uint64_t status_frames = 0;
  std::uint64_t command_encode_failures = 0;  // non-finite command: sent as a release at 0 deg
  std::uint64_t command_saturations = 0;      // outside the DBC range: sent as a release at the clamped angle
  std::uint64_t status_saturations = 0;       // a diagnostic beyond its field (e.g. |e_d| > 2.048 m): clamped
  std::uint64_t safety_frames = 0;
};

class TxEncoder {
 public:
  void reset() noexcept;  // counter back to 0, statistics zero

  // STEERING_COMMAND for this cycle, stamped t_ns. `allow_request` false forces the request bit off (the final
  // release). Each call uses the next counter value: the EPS sees a jump when a frame was lost on the way.
  void steering_command(const core::Outputs& out, bool allow_request, std::int64_t t_ns, hal::CanFrame& frame) noexcept;
  void status(const core::Outputs& out, const LoopReport& loop, std::int64_t t_ns, hal::CanFrame& frame) noexcept;
  // LATCTL_SAFETY: the TX guard's interventions (saturating at 65535), last reason, and whether it replaced the
  // command of this cycle; the relay malfunction latch and the largest E2E score of the RX checks.
  void safety(const TxGuardStats& guard, bool relay_malfunction, std::uint32_t e2e_score_max, std::int64_t t_ns,
              hal::CanFrame& frame) noexcept;

  [[nodiscard]] std::uint8_t next_counter() const noexcept { return counter_; }
  [[nodiscard]] const TxEncodeStats& stats() const noexcept { return stats_; }

 private:
  std::uint8_t counter_ = 0;
  TxEncodeStats stats_{};
};

}  // namespace latctl::app
