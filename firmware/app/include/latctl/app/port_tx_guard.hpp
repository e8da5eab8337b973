// The TX guard of a car port: the last check of every command frame of the car's own message (STEERING_LTA,
// STEERING_LKA, ...) before the bus, written apart from the stage that builds it (port_tx.hpp) and judging the
// frame as the car's EPS and a panda-style checker see it, on the decoded wire values, against the car's documented
// limits of the port file:
//   - the checksum matches and the counter is the previous frame's + 1 (mod 2^bits);
//   - every request bit agrees; a request only in ACTIVE or RAMP_OUT and never with a latched fault;
//   - angle: |angle| <= max; against the previous requesting frame the move is at most the rate of the speed (the
//     up rate when the magnitude grows on the same side, the down rate otherwise); the first requesting frame within
//     one rate step and one quantum of the measured angle;
//   - torque: no torque without the request; |torque| <= max; the change against the previous frame within the
//     up / down rates (up for growth away from zero, down toward it, and past zero at most up); and the command
//     within max_error_to_measured of the EPS's reported torque, unless it is coming down toward it at the down rate;
//     and, when the port gives rt_max_delta, panda's real-time check: within each rt_interval_ms window the torque
//     stays within [min(r, 0) - rt_max_delta, max(r, 0) + rt_max_delta], r the torque the window started from
//     (the first frame and a release start one at 0; the first requesting frame after the interval has passed is
//     judged against it and then starts the next one at its own torque). A refusal counts as a rate violation.
// A frame that breaks a rule is replaced by a release (request off; angle: the previous frame's angle; torque: 0;
// the expected counter, a right checksum) and counted by reason. Real-time safe: noexcept, no heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "latctl/app/port.hpp"
#include "latctl/app/port_tx.hpp"
#include "latctl/app/tx_guard.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/hal/can_frame.hpp"

namespace latctl::app {

class PortTxGuard {
 public:
  // Not real-time. false for a port that sends no car message or whose message or limits are not usable.
  [[nodiscard]] bool configure(const Port& port) noexcept;
  void reset() noexcept;

  // Judges `frame` (the stage's frame of this cycle) against the mode and fault bits it was made with and the
  // inputs of the same cycle; replaces it in place when it breaks a rule. Returns the first rule broken.
  TxGuardReason check(hal::CanFrame& frame, const core::Outputs& out, const core::Inputs& in,
                      const MeasuredTorque& torque) noexcept;

  [[nodiscard]] const TxGuardStats& stats() const noexcept { return stats_; }

 private:
  [[nodiscard]] TxGuardReason judge(const hal::CanFrame& f, const core::Outputs& out, const core::Inputs& in,
                                    const MeasuredTorque& torque, double command, int request) const noexcept;
  [[nodiscard]] TxGuardReason judge_angle(const core::Inputs& in, double angle) const noexcept;
  [[nodiscard]] TxGuardReason judge_torque(const MeasuredTorque& torque, double value) const noexcept;
  void replace(hal::CanFrame& f) const noexcept;

  PortTx tx_{};
  PortTxKind kind_ = PortTxKind::kNone;
  bool configured_ = false;
  bool have_last_ = false;
  bool last_request_ = false;
  double last_command_ = 0.0;
  std::uint8_t last_counter_ = 0;
  bool have_rt_ = false;          // a real-time window is open
  double rt_torque_ = 0.0;        // the torque it started from
  std::int64_t rt_start_ns_ = 0;  // the frame time it started at
  TxGuardStats stats_{};
};

}  // namespace latctl::app
