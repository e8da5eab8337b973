// The mode logic: OFF, STANDBY, ACTIVE, RAMP_OUT, FAULT. One transition at most per cycle, decided from the
// conditions the controller evaluated this cycle; docs/controller.md has the table.
#pragma once

#include <cstdint>

#include "latctl/core/controller_params.hpp"
#include "latctl/core/outputs.hpp"

namespace latctl::core {

struct SupervisorInputs {
  bool request_on = false;  // switch on and its message fresh
  // LKA_REQUEST not fresh: request_on is false, but the switch's state is unknown. Leaving ACTIVE for it needs a
  // fresh rising edge afterwards, and only an off read from a fresh frame re-arms or clears FAULT: a silent bus
  // that comes back with the switch still on is not the driver switching on.
  bool request_stale = false;
  bool fault = false;               // a FAULT condition this cycle (E2E failure, EPS fault, internal non-finite)
  bool signals_ok = false;          // speed, yaw rate, EPS message fresh and plausible, time valid
  bool speed_in_range = false;      // validated speed in [engage_speed_min, speed_max]
  bool eps_ready = false;           // EPS reports ready
  bool lane_available = false;      // a centre line from at least one current line
  bool lane_hold_expired = false;   // no current line for longer than lane_hold_time_s
  bool target_valid = false;        // an error could be computed (current or dead-reckoned centre)
  bool driver_torque_high = false;  // |driver torque| >= threshold this cycle
  bool driver_hands_light = true;   // |driver torque| <= the (lower) engage threshold: the driver is not steering
  bool swa_within_limit = false;    // |measured angle| <= angle limit: a bumpless engage is possible
  bool ramp_agrees = false;         // |last sent command - measured| <= ramp_out_agree
  double dt_s = 0.0;
};

class Supervisor {
 public:
  void configure(const ControllerParams& p) noexcept;
  void reset() noexcept;

  // Decides this cycle's mode. engaged() tells whether it just entered ACTIVE.
  Mode step(const SupervisorInputs& in) noexcept;

  // The command stage found the limits unsatisfiable: hand the wheel back now (request bit off).
  void abort_to_standby() noexcept;
  // A non-finite value appeared after the mode was decided.
  void enter_fault() noexcept;

  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] bool engaged() const noexcept { return engaged_; }
  [[nodiscard]] bool override_detected() const noexcept { return override_detected_; }
  [[nodiscard]] double ramp_time_s() const noexcept { return ramp_time_s_; }
  // ACTIVE ended because signals, the EPS or the request's message failed: STANDBY does not engage again until the
  // request has been seen off (a fresh rising edge of the driver's request, as panda requires), so intermittent data
  // cannot make the controller re-engage on its own again and again.
  [[nodiscard]] bool rearm_needed() const noexcept { return rearm_needed_; }

 private:
  double override_torque_time_s_ = 0.2;
  double ramp_out_time_s_ = 1.0;
  std::uint32_t ramp_max_cycles_ = 200;

  Mode mode_ = Mode::kOff;
  bool engaged_ = false;
  bool override_detected_ = false;
  bool rearm_needed_ = false;
  double override_time_s_ = 0.0;
  double ramp_time_s_ = 0.0;
  std::uint32_t ramp_cycles_ = 0;
};

}  // namespace latctl::core
