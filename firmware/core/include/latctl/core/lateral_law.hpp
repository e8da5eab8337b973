// The seam between the controller's shared stages and its lateral control law. core::Controller owns everything
// every law needs and must not differ between laws: time, input validation, odometry, the lane tracks, the centre
// line and its hold, the ISO 11270 limits, the supervisor and the command limiter. A law turns the lane centre and
// the vehicle signals into a steering-wheel command, and learns afterwards what the limiter did with it (as PX4's
// rate controller is told its saturation). latctl's own law is core::LqrLaw; the baselines of the simulator
// (tools/sim) implement the same interface and run through the very same pipeline.
//
// A cycle calls, in this order: compute() before the supervisor (its validity is one of the supervisor's engage
// and keep conditions), then after_limit() once the mode and the limited command are known. Both run every cycle
// the controller is configured, whatever the mode; reset() runs at configure() and Controller::reset(). There is
// no separate engage call: a law resets its dynamic state in after_limit() whenever the mode is not ACTIVE, so
// the command compute() returns on the engaging cycle already starts from empty integrators (ACTIVE is entered
// only from STANDBY). Real-time: every call is noexcept, allocation-free and bounded in time.
#pragma once

#include <cstdint>

#include "latctl/core/command_limiter.hpp"
#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/outputs.hpp"

namespace latctl::core {

// What Controller::configure() answers (and core::LqrLaw::configure() for its part).
enum class ConfigureStatus : std::uint8_t {
  kOk,
  kBadVehicle,
  kBadParams,
  kBadGainTable,
  kPeriodMismatch,  // the gain table was solved for another sample period than nominal_period_s
  kOversteerLimit,
};

[[nodiscard]] const char* to_string(ConfigureStatus s) noexcept;

struct LawInput {
  double dt_s = 0.0;            // this cycle's time step (0 on the first cycle and after a time fault)
  double speed_mps = 0.0;       // last valid speed (the limits are taken at the same speed)
  double yaw_rate_rad_s = 0.0;  // last valid yaw rate (the estimator's, bias removed, when `estimated`)
  double swa_meas_rad = 0.0;    // last valid measured steering-wheel angle
  // The Kalman estimator's states (when configured and holding a lane): the body's lateral velocity and the angle
  // sensor's offset (in which a steady side force partly shows).
  bool estimated = false;
  double vy_mps = 0.0;
  double swa_offset_rad = 0.0;
  // The lane centre in the current vehicle frame: measured this cycle or dead-reckoned during the hold. Null when
  // there is none (no usable line and the hold expired or never had a centre).
  const LanePolynomial* centre = nullptr;
  Mode previous_mode = Mode::kOff;  // the supervisor's mode at the end of the last cycle
};

struct LawReference {
  bool valid = false;        // a reference could be computed this cycle (the supervisor's target_valid)
  bool finite = true;        // everything the law computed is finite; false -> internal_non_finite, FAULT
  double swa_cmd_rad = 0.0;  // the steering-wheel command ACTIVE hands to the limiter (any inner loop included)
};

// What became of the command, for the law's integrators and anti-windup.
struct LawFeedback {
  Mode mode = Mode::kOff;    // this cycle's final mode
  bool sent = false;         // a limited command went out with the request bit on (ACTIVE or RAMP_OUT)
  double u_rad = 0.0;        // what was limited: the law's command in ACTIVE, the ramp in RAMP_OUT
  LimitedCommand limited{};  // the limiter's result for u_rad (meaningful when sent)
  double dt_s = 0.0;
};

class LateralLaw {
 public:
  LateralLaw() = default;
  LateralLaw(const LateralLaw&) = default;
  LateralLaw& operator=(const LateralLaw&) = default;
  virtual ~LateralLaw() = default;

  // Back to the state right after the law was configured.
  virtual void reset() noexcept = 0;

  // This cycle's reference, before the supervisor decides the mode.
  [[nodiscard]] virtual LawReference compute(const LawInput& in) noexcept = 0;

  // After the supervisor and the limiter: commit the law's state for this cycle and write the law's part of the
  // diagnostics (errors, curvature, feedforward, gains, reference, return path; the controller writes the rest).
  virtual void after_limit(const LawFeedback& feedback, Diagnostics& diag) noexcept = 0;
};

}  // namespace latctl::core
