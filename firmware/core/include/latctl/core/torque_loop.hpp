// The torque inner loop: for an EPS that takes a torque command (most production lane-keeping EPS units), it turns
// the controller's steering-wheel-angle command into a torque command, with the measured steering-wheel angle and
// rate as feedback:
//
//   e = swa_cmd - swa_meas                       (deg)
//   u = kp e + i - kd swa_rate_meas              (command units; i the integral, ki e per second)
//
// and then the car's torque limits, in this order (each rule as the receiving EPS and panda-style checkers apply it):
//   1. |u| <= max;
//   2. the difference to the torque the EPS reports: u within [min(meas - err, -err), max(meas + err, err)], so a
//      command may always reach +-err, and otherwise stays within err of what the motor delivers;
//   3. the rate against the last command sent: a growing magnitude by at most up per frame, a shrinking one by at
//      most down per frame, through zero at most up beyond it. The rate wins over rule 2: a command far beyond the
//      measured torque comes down by `down` per frame, not in one step;
//   4. the result is a whole number of command units (the wire's integer), rounded toward the allowed side.
// Anti-windup: the integral does not grow while the output is limited in the direction it would push (conditional
// integration), and it is clamped to +-integral_max.
// With request off the command is 0 and the loop resets (the EPS takes no torque without the request bit).
// Units are the port's command units (e.g. Toyota's STEER_TORQUE_CMD, +-1500): the gains are per degree of angle
// error, the limits per frame. Real-time safe: noexcept, no heap.
#pragma once

namespace latctl::core {

struct TorqueLoopParams {
  double kp_per_deg = 0.0;             // command units per degree of angle error
  double ki_per_deg_s = 0.0;           // per degree-second of angle error
  double kd_per_deg_s = 0.0;           // per deg/s of measured steering-wheel rate (damping; units * s / deg)
  double integral_max = 0.0;           // |i| <= this, command units
  double max = 0.0;                    // |u| <= this, command units
  double rate_up_per_frame = 0.0;      // growth of |u| per frame
  double rate_down_per_frame = 0.0;    // decay of |u| per frame
  double max_error_to_measured = 0.0;  // rule 2; 0: no such rule (an EPS that reports no torque)
};

// Refuses non-finite or negative values, a zero max or rate, and a rate step above max.
[[nodiscard]] bool torque_loop_params_valid(const TorqueLoopParams& p) noexcept;

struct TorqueLoopInput {
  bool request = false;              // the controller asks to steer this frame
  double swa_cmd_deg = 0.0;          // the angle command (after the controller's own saturation and rate limit)
  double swa_meas_deg = 0.0;         // measured steering-wheel angle
  double swa_rate_meas_deg_s = 0.0;  // its rate
  double eps_torque_meas = 0.0;      // the torque the EPS reports, command units (used with max_error_to_measured)
  double dt_s = 0.0;                 // time since the last frame (the integral's step); <= 0: no integration
};

struct TorqueLoopOutput {
  double command = 0.0;           // whole command units
  double unlimited = 0.0;         // kp e + i - kd rate, before the limits
  bool limited = false;           // a limit changed the command
  bool measured_limited = false;  // rule 2 was the binding one
};

// The allowed interval of rules 1-3 for the next frame after `last` (the last command sent), with the measured
// torque `meas`: lo <= u <= hi. Both are exact in command units when the limits and `last` are whole numbers.
struct TorqueWindow {
  double lo = 0.0;
  double hi = 0.0;
  bool measured_binding_hi = false;
  bool measured_binding_lo = false;
};
[[nodiscard]] TorqueWindow torque_window(const TorqueLoopParams& p, double last, double meas) noexcept;

class TorqueLoop {
 public:
  // false (and the loop stays unconfigured: every step returns 0) when the parameters are not valid.
  [[nodiscard]] bool configure(const TorqueLoopParams& params) noexcept;
  void reset() noexcept;  // integral and last command 0

  TorqueLoopOutput step(const TorqueLoopInput& in) noexcept;

  [[nodiscard]] double last_command() const noexcept { return last_; }
  [[nodiscard]] double integral() const noexcept { return integral_; }
  [[nodiscard]] const TorqueLoopParams& params() const noexcept { return params_; }

 private:
  TorqueLoopParams params_{};
  bool configured_ = false;
  double integral_ = 0.0;
  double last_ = 0.0;
};

}  // namespace latctl::core
