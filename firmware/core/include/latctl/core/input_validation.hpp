// Plausibility of one cycle's inputs: a signal that is not fresh, non-finite or absurd is rejected here and never
// reaches the controller's state; each rejection sets its fault bit.
#pragma once

#include <cstdint>

#include "latctl/core/controller_params.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

struct CheckedLane {
  bool ok = false;
  LanePolynomial poly;
  double exposure_time_s = 0.0;  // when the frame was taken: its arrival time less camera_latency_s
};

struct CheckedInputs {
  bool speed_ok = false;
  double speed_mps = 0.0;
  bool yaw_rate_ok = false;
  double yaw_rate_rad_s = 0.0;
  bool eps_ok = false;  // angle, rate, torque and state all usable
  double swa_meas_rad = 0.0;
  double swa_rate_rad_s = 0.0;
  double driver_torque_nm = 0.0;
  EpsState eps_state = EpsState::kNotReady;
  bool request_on = false;     // switch on AND its message fresh; anything else counts as off
  bool request_fresh = false;  // LKA_REQUEST fresh: an off is the driver's, not a silent bus
  CheckedLane left;
  CheckedLane right;
  bool e2e_failure = false;
  bool relay_malfunction = false;  // no fault bit of its own (all 16 are taken): LATCTL_SAFETY carries it
  std::uint16_t fault_bits = 0;    // the *_invalid, eps_fault and e2e_failure bits of fault_bit
};

// A lane line is usable when its message is fresh, every coefficient is finite and within the configured bounds,
// quality and view range reach their minimum, and the frame arrived no later than one nominal period after time_s
// and no earlier than lane_max_age_s before it (time_s must be finite for any line to pass). Its age is judged on
// arrival; check_inputs() then dates it back by camera_latency_s to when it was taken.
[[nodiscard]] bool lane_line_usable(const LaneLineInput& l, double time_s, const ControllerParams& p) noexcept;

[[nodiscard]] CheckedInputs check_inputs(const Inputs& in, const VehicleParams& v, const ControllerParams& p) noexcept;

}  // namespace latctl::core
