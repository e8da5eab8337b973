// The controller step: time -> validation -> odometry -> lane tracks -> centre line and hold -> the law ->
// limits and supervisor -> steering chain (ramp, saturation, rate limit) -> the law's feedback -> outputs.
// Nothing here allocates, throws or reads a clock.
#include "latctl/core/controller.hpp"

#include <algorithm>
#include <cmath>

#include "latctl/core/command_limiter.hpp"
#include "latctl/core/dead_reckoning.hpp"
#include "latctl/core/steady_state.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {
namespace {

bool positive(double v) noexcept { return std::isfinite(v) && v > 0.0; }

EstimatorParams estimator_params(const ControllerParams& p) noexcept {
  EstimatorParams e;
  EstimatorNoise& n = e.noise;
  n.gyro_noise_rad_s = p.estimator_gyro_noise_rad_s;
  n.gyro_bias_rad_s = p.estimator_gyro_bias_rad_s;
  n.gyro_bias_drift_rad_s = p.estimator_gyro_bias_drift_rad_s;
  n.swa_noise_rad = p.estimator_swa_noise_rad;
  n.swa_offset_rad = p.estimator_swa_offset_rad;
  n.swa_offset_drift_rad = p.estimator_swa_offset_drift_rad;
  n.lateral_accel_noise_mps2 = p.estimator_lateral_accel_noise_mps2;
  n.yaw_accel_noise_rad_s2 = p.estimator_yaw_accel_noise_rad_s2;
  n.lane_offset_noise_m = p.estimator_lane_offset_noise_m;
  n.lane_heading_noise_rad = p.estimator_lane_heading_noise_rad;
  n.curvature_noise_per_m = p.estimator_curvature_noise_per_m;
  n.curvature_rate_noise_per_m2 = p.estimator_curvature_rate_noise_per_m2;
  n.camera = {p.estimator_camera_c0_noise_m, p.estimator_camera_c1_noise_rad, p.estimator_camera_c2_noise_per_m,
              p.estimator_camera_c3_noise_per_m2};
  n.lane_width_m = p.estimator_lane_width_noise_m;
  e.reset_m = p.lane_filter_reset_m;
  return e;
}

bool vehicle_usable(const VehicleParams& v) noexcept {
  return positive(v.mass_kg) && positive(v.yaw_inertia_kgm2) && positive(v.lf_m) && positive(v.lr_m) &&
         positive(v.cf_axle_n_per_rad) && positive(v.cr_axle_n_per_rad) && positive(v.steering_ratio) &&
         positive(v.max_swa_rad) && positive(v.max_swa_rate_rad_s);
}

ConfigureStatus check_vehicle_and_params(const VehicleParams& vehicle, const ControllerParams& params) noexcept {
  if (!vehicle_usable(vehicle)) return ConfigureStatus::kBadVehicle;
  if (first_invalid_field(params) != nullptr) return ConfigureStatus::kBadParams;
  return ConfigureStatus::kOk;
}

// The steady-state steer per curvature (L + Kv v^2) maps the ISO limits to the wheel; for an oversteering car it
// shrinks towards the critical speed, where the limits would collapse to zero. Checked for every law.
bool limits_hold(const VehicleParams& vehicle, const ControllerParams& params) noexcept {
  const double vmax = params.speed_max_mps;
  return vehicle.wheelbase_m() + vehicle.understeer_gradient() * vmax * vmax >= 0.25 * vehicle.wheelbase_m();
}

}  // namespace

const char* to_string(ConfigureStatus s) noexcept {
  switch (s) {
    case ConfigureStatus::kOk: return "ok";
    case ConfigureStatus::kBadVehicle: return "vehicle parameters not finite and positive";
    case ConfigureStatus::kBadParams: return "controller parameters invalid";
    case ConfigureStatus::kBadGainTable: return "gain table empty or invalid";
    case ConfigureStatus::kPeriodMismatch:
      return "gain table solved for another sample period than the loop's (nominal_period_s)";
    case ConfigureStatus::kOversteerLimit:
      return "vehicle oversteers so much that L + Kv v^2 < L/4 within the speed range";
  }
  return "?";
}

// ---- Configuration ----

ConfigureStatus Controller::configure(const VehicleParams& vehicle, const ControllerParams& params,
                                      const GainTable& table) noexcept {
  configured_ = false;
  if (const ConfigureStatus s = check_vehicle_and_params(vehicle, params); s != ConfigureStatus::kOk) return s;
  if (!table.valid()) return ConfigureStatus::kBadGainTable;
  if (!limits_hold(vehicle, params)) return ConfigureStatus::kOversteerLimit;
  if (const ConfigureStatus s = lqr_.configure(vehicle, params, table); s != ConfigureStatus::kOk) return s;
  adopt(vehicle, params, lqr_);
  return ConfigureStatus::kOk;
}

ConfigureStatus Controller::configure(const VehicleParams& vehicle, const ControllerParams& params,
                                      LateralLaw& law) noexcept {
  configured_ = false;
  if (const ConfigureStatus s = check_vehicle_and_params(vehicle, params); s != ConfigureStatus::kOk) return s;
  if (!limits_hold(vehicle, params)) return ConfigureStatus::kOversteerLimit;
  adopt(vehicle, params, law);
  return ConfigureStatus::kOk;
}

bool Controller::set_command_quantum(double quantum_rad) noexcept {
  if (!(quantum_rad >= 0.0 && quantum_rad <= kRadPerDeg)) return false;
  command_quantum_rad_ = quantum_rad;
  return true;
}

void Controller::adopt(const VehicleParams& vehicle, const ControllerParams& params, LateralLaw& law) noexcept {
  vehicle_ = vehicle;
  command_quantum_rad_ = 0.0;
  params_ = params;
  law_ = &law;
  centre_ = CentreLineEstimator(params.lane_width_default_m, params.lane_width_min_m, params.lane_width_max_m);
  estimator_.configure(vehicle, estimator_params(params));
  supervisor_.configure(params);
  configured_ = true;
  reset();
}

void Controller::reset() noexcept {
  have_time_ = false;
  last_time_s_ = 0.0;
  odometry_.reset();
  left_track_.reset();
  right_track_.reset();
  centre_.reset();
  held_centre_ = HeldCentre{};
  estimator_.reset();
  left_exposure_s_ = 0.0;
  right_exposure_s_ = 0.0;
  have_left_exposure_ = false;
  have_right_exposure_ = false;
  frame_pair_inconsistent_ = false;
  lane_lost_time_s_ = 0.0;
  speed_mps_ = 0.0;
  yaw_rate_rps_ = 0.0;
  swa_meas_rad_ = 0.0;
  supervisor_.reset();
  prev_cmd_rad_ = 0.0;
  cmd_held_s_ = 0.0;
  ramp_target_rad_ = 0.0;
  law_->reset();
}

// ---- The step ----

void Controller::step(const Inputs& in, Outputs& out) noexcept {
  out = Outputs{};
  if (!configured_) {
    out.mode = Mode::kFault;
    out.fault_bits = fault_bit::fault_latched;
    return;
  }
  Cycle c;
  c.dt_s = update_time(in.time_s, c.time_ok);
  if (!c.time_ok) c.bits |= fault_bit::time_invalid;
  const CheckedInputs checked = validate(in, c);
  if (params_.estimator_kalman) {
    estimate(in, checked, c);  // the estimator predicts the pose itself: the odometry is not needed
  } else {
    dead_reckon(in, c);
    track_lanes(checked, c);
    find_centre(c);
  }
  const LawReference ref = run_law(c);
  supervise(checked, ref, c);
  const LawFeedback feedback = steer(ref, c);
  law_->after_limit(feedback, out.diag);
  report(c, out);
}

// 1. Time. dt from the input time; a time fault gives dt = 0 (or max_dt_s for a stalled loop).
double Controller::update_time(double time_s, bool& time_ok) noexcept {
  time_ok = true;
  if (!std::isfinite(time_s)) {
    time_ok = false;
    return 0.0;
  }
  if (!have_time_) {  // first cycle: nothing to measure dt against, nothing may move
    have_time_ = true;
    last_time_s_ = time_s;
    return 0.0;
  }
  const double raw = time_s - last_time_s_;
  if (raw > 0.0 && raw <= params_.max_dt_s) {
    last_time_s_ = time_s;
    return raw;
  }
  time_ok = false;
  if (raw > params_.max_dt_s) {
    // A stalled loop: integrate and rate-limit over at most max_dt, never over the whole gap.
    last_time_s_ = time_s;
    return params_.max_dt_s;
  }
  if (raw < 0.0) {
    // The clock went backwards: time stamps taken before mean nothing now (poses still do).
    last_time_s_ = time_s;
    odometry_.clear_history();
    left_track_.reset();
    right_track_.reset();
    estimator_.reset();
    have_left_exposure_ = false;
    have_right_exposure_ = false;
  }
  return 0.0;
}

// 2. Validation: only checked values reach the state; otherwise the last valid one is kept.
CheckedInputs Controller::validate(const Inputs& in, Cycle& c) noexcept {
  const CheckedInputs checked = check_inputs(in, vehicle_, params_);
  c.bits |= checked.fault_bits;
  if (checked.speed_ok) speed_mps_ = checked.speed_mps;
  if (checked.yaw_rate_ok) yaw_rate_rps_ = checked.yaw_rate_rad_s;
  if (checked.eps_ok) swa_meas_rad_ = checked.swa_meas_rad;
  return checked;
}

// 3. Odometry: the pose from speed and yaw rate. The body slides sideways in a turn (steady-state sideslip at the
// curvature r / v, written without the division so that it holds down to standstill): dead reckoning along the
// x axis alone drifts a held line by v dt beta.
void Controller::dead_reckon(const Inputs& in, const Cycle& c) noexcept {
  if (!std::isfinite(in.time_s)) return;
  const double vy = steady_state_sideslip_factor_m(vehicle_, speed_mps_) * yaw_rate_rps_;
  odometry_.advance(in.time_s, c.dt_s, speed_mps_, yaw_rate_rps_, vy);
}

// 4. Lane tracks: each line moved from its frame's pose to the current one, new frames filtered in.
void Controller::track_lanes(const CheckedInputs& checked, Cycle& c) noexcept {
  const LaneFilterParams filter{params_.lane_filter_gain, params_.lane_filter_reset_m,
                                params_.dead_reckoning_max_heading_change_rad};
  c.left_ok = left_track_.update(checked.left, odometry_, filter, c.left_now);
  c.right_ok = right_track_.update(checked.right, odometry_, filter, c.right_now);
  if (!c.left_ok) c.bits |= fault_bit::lane_left_invalid;
  if (!c.right_ok) c.bits |= fault_bit::lane_right_invalid;
}

// 5. Centre line; when no line is usable, the last centre is dead-reckoned for at most lane_hold_time_s.
void Controller::find_centre(Cycle& c) noexcept {
  const CentreLine centre = centre_.update(c.left_ok ? &c.left_now : nullptr, c.right_ok ? &c.right_now : nullptr);
  c.lane_available = centre.source != CentreSource::kNone;
  if (c.lane_available) {
    lane_lost_time_s_ = 0.0;
    held_centre_ = HeldCentre{true, centre.poly, odometry_.pose()};
    c.centre = centre.poly;
    c.have_centre = true;
    if (centre.source != CentreSource::kBoth) c.bits |= fault_bit::lane_degraded;
  } else {
    lane_lost_time_s_ += c.dt_s;
    c.bits |= fault_bit::lane_lost;
    if (held_centre_.valid && lane_lost_time_s_ <= params_.lane_hold_time_s) {
      c.have_centre = move_polynomial(held_centre_.poly, relative_pose(held_centre_.anchor, odometry_.pose()),
                                      params_.dead_reckoning_max_heading_change_rad, c.centre);
    }
  }
  c.hold_expired = !c.lane_available && lane_lost_time_s_ > params_.lane_hold_time_s;
}

// 3-5 with the Kalman estimator: predict over the cycle, correct with each new camera frame at its exposure, and
// the centre line is the estimate's. The lane counts as available while a usable line arrives; without one the
// estimate is predicted on for at most lane_hold_time_s and then dropped.
void Controller::estimate(const Inputs& in, const CheckedInputs& checked, Cycle& c) noexcept {
  estimator_.predict(in.time_s, c.dt_s, speed_mps_, swa_meas_rad_, checked.yaw_rate_ok, checked.yaw_rate_rad_s);
  c.left_ok = checked.left.ok;
  c.right_ok = checked.right.ok;
  if (!c.left_ok) c.bits |= fault_bit::lane_left_invalid;
  if (!c.right_ok) c.bits |= fault_bit::lane_right_invalid;
  const CheckedLane& l = checked.left;
  const CheckedLane& r = checked.right;
  const bool new_left = l.ok && (!have_left_exposure_ || l.exposure_time_s > left_exposure_s_);
  const bool new_right = r.ok && (!have_right_exposure_ || r.exposure_time_s > right_exposure_s_);
  if (new_left && new_right && std::fabs(l.exposure_time_s - r.exposure_time_s) <= 1e-6) {
    c.frame_taken = take_frame(&l.poly, &r.poly, l.exposure_time_s);
  } else if (new_left && new_right && r.exposure_time_s < l.exposure_time_s) {
    c.frame_taken = take_frame(nullptr, &r.poly, r.exposure_time_s);
    c.frame_taken = take_frame(&l.poly, nullptr, l.exposure_time_s) || c.frame_taken;
  } else {
    if (new_left) c.frame_taken = take_frame(&l.poly, nullptr, l.exposure_time_s);
    if (new_right) c.frame_taken = take_frame(nullptr, &r.poly, r.exposure_time_s) || c.frame_taken;
  }
  if (new_left) {
    left_exposure_s_ = l.exposure_time_s;
    have_left_exposure_ = true;
  }
  if (new_right) {
    right_exposure_s_ = r.exposure_time_s;
    have_right_exposure_ = true;
  }

  c.lane_available =
      (c.left_ok || c.right_ok) && !(c.left_ok && c.right_ok && frame_pair_inconsistent_) && estimator_.initialised();
  if (c.lane_available) {
    lane_lost_time_s_ = 0.0;
    if (!(c.left_ok && c.right_ok)) c.bits |= fault_bit::lane_degraded;
  } else {
    lane_lost_time_s_ += c.dt_s;
    c.bits |= fault_bit::lane_lost;
  }
  c.hold_expired = !c.lane_available && lane_lost_time_s_ > params_.lane_hold_time_s;
  if (c.hold_expired) estimator_.drop_lane();
  c.have_centre = estimator_.initialised() && (c.lane_available || !c.hold_expired);
  if (c.have_centre) c.centre = estimator_.centre();
}

// One camera frame (one line or both, taken at the same time) into the estimator, as a centre line.
bool Controller::take_frame(const LanePolynomial* left, const LanePolynomial* right, double exposure_time_s) noexcept {
  const CentreLine centre = centre_.update(left, right);
  if (left != nullptr && right != nullptr) frame_pair_inconsistent_ = centre.inconsistent;
  if (centre.source == CentreSource::kNone) return false;
  return estimator_.correct(CentreMeasurement{centre.poly, exposure_time_s, centre.source == CentreSource::kBoth});
}

// 6. The law: its reference for this cycle, and whether it could make one.
LawReference Controller::run_law(const Cycle& c) noexcept {
  LawInput li;
  li.dt_s = c.dt_s;
  li.speed_mps = speed_mps_;
  li.yaw_rate_rad_s = yaw_rate_rps_;
  li.swa_meas_rad = swa_meas_rad_;
  if (params_.estimator_kalman && estimator_.initialised()) {
    const EstVec& x = estimator_.state();
    li.estimated = true;
    li.yaw_rate_rad_s = x(est::kYawRate);
    li.vy_mps = x(est::kVy);
    li.swa_offset_rad = x(est::kSwaOffset);
  }
  li.centre = c.have_centre ? &c.centre : nullptr;
  li.previous_mode = supervisor_.mode();
  return law_->compute(li);  // a virtual call: measured free (docs/controller.md, "The law seam")
}

// 7. Limits at the validated speed, then the supervisor's mode for this cycle.
void Controller::supervise(const CheckedInputs& in, const LawReference& ref, Cycle& c) noexcept {
  const ControllerParams& p = params_;
  c.target_valid = c.have_centre && ref.valid;
  c.internal_ok = ref.finite;
  if (!c.internal_ok) c.bits |= fault_bit::internal_non_finite;
  c.limits = steering_limits(vehicle_, p, speed_mps_);
  SupervisorInputs s;
  s.request_on = in.request_on;
  s.request_stale = !in.request_fresh;
  s.fault = in.e2e_failure || in.relay_malfunction || (in.eps_ok && in.eps_state == EpsState::kFault) || !c.internal_ok;
  s.signals_ok = in.speed_ok && in.yaw_rate_ok && in.eps_ok && c.time_ok;
  s.speed_in_range = in.speed_ok && in.speed_mps >= p.engage_speed_min_mps && in.speed_mps <= p.speed_max_mps;
  s.eps_ready = in.eps_ok && in.eps_state == EpsState::kReady;
  s.lane_available = c.lane_available;
  s.lane_hold_expired = c.hold_expired;
  s.target_valid = c.target_valid;
  s.driver_torque_high = in.eps_ok && std::fabs(in.driver_torque_nm) >= p.driver_override_torque_nm;
  s.driver_hands_light = in.eps_ok && std::fabs(in.driver_torque_nm) <= p.engage_max_driver_torque_nm;
  s.swa_within_limit = in.eps_ok && std::fabs(in.swa_meas_rad) <= c.limits.angle_rad;
  // The supervisor's mode is still last cycle's final one here: RAMP_OUT already running compares with its target.
  c.was_ramping = supervisor_.mode() == Mode::kRampOut;
  s.ramp_agrees = std::fabs(prev_cmd_rad_ - (c.was_ramping ? ramp_target_rad_ : swa_meas_rad_)) <= p.ramp_out_agree_rad;
  s.dt_s = c.dt_s;
  c.mode = supervisor_.step(s);
  if (supervisor_.override_detected()) c.bits |= fault_bit::driver_override;
}

// 8. Steering chain. ACTIVE: the law's command; RAMP_OUT: towards the angle the wheel had when it began. Either goes
// through saturation and the rate limit against the command sent last cycle. Outside ACTIVE/RAMP_OUT the command is
// the measured angle (clamped, so that no frame on the bus ever carries an out-of-limit command), request bit off.
LawFeedback Controller::steer(const LawReference& ref, Cycle& c) noexcept {
  // On the wire's grid toward zero, so that the released command (and RAMP_OUT's target) is inside the limit as
  // decoded too.
  const double meas_clamped =
      quantize_toward_zero(std::clamp(swa_meas_rad_, -c.limits.angle_rad, c.limits.angle_rad), command_quantum_rad_);
  // RAMP_OUT goes to the angle the wheel had when it began, not to the angle measured each cycle: a driver who keeps
  // turning would otherwise be followed (the EPS moves the wheel to the command plus whatever the driver adds, the
  // command follows the wheel, and so on until the angle limit).
  if (c.mode == Mode::kRampOut && !c.was_ramping) ramp_target_rad_ = meas_clamped;
  LawFeedback fb;
  fb.dt_s = c.dt_s;
  c.cmd_rad = meas_clamped;
  if (c.mode == Mode::kActive || c.mode == Mode::kRampOut) {
    if (supervisor_.engaged()) prev_cmd_rad_ = meas_clamped;  // bumpless: start from where the wheel is
    const double ramp_step = params_.ramp_out_rate_rad_s * c.dt_s;
    fb.u_rad = c.mode == Mode::kActive ? ref.swa_cmd_rad : rate_limit(prev_cmd_rad_, ramp_target_rad_, ramp_step);
    fb.limited =
        limit_command(fb.u_rad, prev_cmd_rad_, c.limits, c.dt_s, WireQuantum{command_quantum_rad_, cmd_held_s_});
    if (fb.limited.angle_limited || fb.limited.rate_limited) c.bits |= fault_bit::limit_active;
    if (!std::isfinite(fb.limited.swa_rad)) {
      c.bits |= fault_bit::internal_non_finite;
      supervisor_.enter_fault();
    } else if (fb.limited.conflict) {
      // Speed rose so fast that the angle limit shrank by more than one rate step: both limits cannot hold while
      // steering, so the wheel is handed back (the request bit drops) instead of breaking either.
      c.bits |= fault_bit::limit_conflict;
      supervisor_.abort_to_standby();
    } else {
      c.cmd_rad = fb.limited.swa_rad;
      c.request = true;
      fb.sent = true;
    }
    c.mode = supervisor_.mode();
  }
  cmd_held_s_ = c.cmd_rad == prev_cmd_rad_ ? cmd_held_s_ + c.dt_s : 0.0;
  prev_cmd_rad_ = c.cmd_rad;
  fb.mode = c.mode;
  return fb;
}

// 9. Outputs and the shared diagnostics (the law wrote its own in after_limit()).
void Controller::report(const Cycle& c, Outputs& out) const noexcept {
  out.swa_cmd_deg = c.cmd_rad * kDegPerRad;
  out.steer_request = c.request;
  out.mode = c.mode;
  out.fault_bits = c.mode == Mode::kFault ? static_cast<std::uint16_t>(c.bits | fault_bit::fault_latched) : c.bits;
  Diagnostics& d = out.diag;
  d.swa_limit_deg = c.limits.angle_rad * kDegPerRad;
  d.swa_rate_limit_deg_s = c.limits.rate_rad_s * kDegPerRad;
  d.speed_used_mps = speed_mps_;
  d.dt_s = c.dt_s;
  d.lane_width_m = centre_.lane_width_m();
  d.lane_lost_time_s = lane_lost_time_s_;
  d.target_valid = c.target_valid;
  if (params_.estimator_kalman) {
    const EstVec& x = estimator_.state();
    d.est_gyro_bias_rad_s = x(est::kGyroBias);
    d.est_swa_offset_rad = x(est::kSwaOffset);
    d.est_vy_mps = x(est::kVy);
    d.est_frame = c.frame_taken && estimator_.last_frame_corrected();
    d.est_nis = d.est_frame ? estimator_.last_nis() : 0.0;
  }
}

}  // namespace latctl::core
