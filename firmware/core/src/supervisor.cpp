// Mode transitions.
#include "latctl/core/supervisor.hpp"

#include <cmath>

namespace latctl::core {

void Supervisor::configure(const ControllerParams& p) noexcept {
  override_torque_time_s_ = p.driver_override_time_s;
  ramp_out_time_s_ = p.ramp_out_time_s;
  // A clock that stops advancing must not keep the request bit set for ever: RAMP_OUT also ends after twice its
  // nominal number of cycles.
  ramp_max_cycles_ = static_cast<std::uint32_t>(std::ceil(2.0 * p.ramp_out_time_s / p.nominal_period_s - 1e-9));
  reset();
}

void Supervisor::reset() noexcept {
  mode_ = Mode::kOff;
  engaged_ = false;
  override_detected_ = false;
  rearm_needed_ = false;
  override_time_s_ = 0.0;
  ramp_time_s_ = 0.0;
  ramp_cycles_ = 0;
}

void Supervisor::abort_to_standby() noexcept {
  engaged_ = false;
  mode_ = Mode::kStandby;
}

void Supervisor::enter_fault() noexcept {
  engaged_ = false;
  mode_ = Mode::kFault;
}

Mode Supervisor::step(const SupervisorInputs& in) noexcept {
  engaged_ = false;
  const double dt = in.dt_s > 0.0 ? in.dt_s : 0.0;
  override_time_s_ = in.driver_torque_high ? override_time_s_ + dt : 0.0;
  override_detected_ = in.driver_torque_high && override_time_s_ >= override_torque_time_s_;
  // The request seen off on a fresh frame: the next one is a fresh rising edge.
  if (!in.request_on && !in.request_stale) rearm_needed_ = false;

  if (in.fault && mode_ != Mode::kFault) {
    mode_ = Mode::kFault;
    return mode_;
  }
  // Each transition is written where it happens: engaged_ is set only on STANDBY -> ACTIVE, the ramp restarts only
  // on ACTIVE -> RAMP_OUT (the only ways into those modes).
  // The switch's one branch gcc adds for a value outside Mode cannot be taken: mode_ is only ever assigned one of
  // the five enumerators.
  switch (mode_) {  // GCOVR_EXCL_BR_LINE
    case Mode::kOff:
      if (in.request_on) mode_ = Mode::kStandby;
      break;
    case Mode::kStandby: {
      const bool engage_ok = in.request_on && in.signals_ok && in.speed_in_range && in.eps_ready && in.lane_available &&
                             in.target_valid && !in.driver_torque_high && in.driver_hands_light &&
                             in.swa_within_limit && !rearm_needed_;
      if (!in.request_on) {
        mode_ = Mode::kOff;
      } else if (engage_ok) {
        mode_ = Mode::kActive;
        engaged_ = true;
      }
      break;
    }
    case Mode::kActive: {
      const bool keep = in.request_on && in.signals_ok && in.speed_in_range && in.eps_ready && in.target_valid &&
                        !in.lane_hold_expired && !override_detected_;
      if (!keep) {
        // Lost data, EPS or request message: a fault-driven disengage. Lane, speed range, the driver's override
        // and the driver's switch (read off from a fresh frame) are not.
        if (!in.signals_ok || !in.eps_ready || in.request_stale) rearm_needed_ = true;
        mode_ = Mode::kRampOut;
        ramp_time_s_ = 0.0;
        ramp_cycles_ = 0;
      }
      break;
    }
    case Mode::kRampOut:
      ramp_time_s_ += dt;
      ++ramp_cycles_;
      if (in.ramp_agrees || ramp_time_s_ >= ramp_out_time_s_ || ramp_cycles_ >= ramp_max_cycles_) {
        mode_ = in.request_on ? Mode::kStandby : Mode::kOff;
      }
      break;
    case Mode::kFault:
      // Latched: only a switch seen off (with the cause gone) clears it; switching on again then starts from OFF.
      if (!in.request_on && !in.request_stale && !in.fault) mode_ = Mode::kOff;
      break;
  }
  return mode_;
}

}  // namespace latctl::core
