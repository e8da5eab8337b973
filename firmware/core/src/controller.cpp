// The controller step: validation -> odometry -> lane tracks -> centre line -> error -> gains + feedforward ->
// supervisor -> inner loop -> saturation -> rate limit. Nothing here allocates, throws or reads a clock.
#include "latctl/core/controller.hpp"

#include <algorithm>
#include <cmath>

#include "latctl/core/command_limiter.hpp"
#include "latctl/core/dead_reckoning.hpp"
#include "latctl/core/feedforward.hpp"
#include "latctl/core/input_validation.hpp"
#include "latctl/core/lane_error.hpp"
#include "latctl/core/steady_state.hpp"
#include "latctl/core/steering_limits.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {
namespace {

bool positive(double v) noexcept { return std::isfinite(v) && v > 0.0; }

bool vehicle_usable(const VehicleParams& v) noexcept {
  return positive(v.mass_kg) && positive(v.yaw_inertia_kgm2) && positive(v.lf_m) && positive(v.lr_m) &&
         positive(v.cf_axle_n_per_rad) && positive(v.cr_axle_n_per_rad) && positive(v.steering_ratio) &&
         positive(v.max_swa_rad) && positive(v.max_swa_rate_rad_s);
}

}  // namespace

const char* to_string(ConfigureStatus s) noexcept {
  switch (s) {
    case ConfigureStatus::ok: return "ok";
    case ConfigureStatus::bad_vehicle: return "vehicle parameters not finite and positive";
    case ConfigureStatus::bad_params: return "controller parameters invalid";
    case ConfigureStatus::bad_gain_table: return "gain table empty or invalid";
    case ConfigureStatus::period_mismatch:
      return "gain table solved for another sample period than the loop's (nominal_period_s)";
    case ConfigureStatus::oversteer_limit:
      return "vehicle oversteers so much that L + Kv v^2 < L/4 within the speed range";
  }
  return "?";
}

ConfigureStatus Controller::configure(const VehicleParams& vehicle, const ControllerParams& params,
                                      const GainTable& table) noexcept {
  configured_ = false;
  if (!vehicle_usable(vehicle)) return ConfigureStatus::bad_vehicle;
  if (first_invalid_field(params) != nullptr) return ConfigureStatus::bad_params;
  if (!table.valid()) return ConfigureStatus::bad_gain_table;
  // Two periods that are the same number written twice (0.01 from the table, 0.01 from [controller]) compare
  // equal; anything else is a different design.
  const double table_period = table.identity().period_s;
  if (!(std::isfinite(table_period) && table_period > 0.0 &&
        std::fabs(table_period - params.nominal_period_s) <= 1e-9 * params.nominal_period_s)) {
    return ConfigureStatus::period_mismatch;
  }
  // The steady-state steer per curvature (L + Kv v^2) maps the ISO limits to the wheel; for an oversteering car it
  // shrinks towards the critical speed, where the limits would collapse to zero.
  const double vmax = params.speed_max_mps;
  if (!(vehicle.wheelbase_m() + vehicle.understeer_gradient() * vmax * vmax >= 0.25 * vehicle.wheelbase_m())) {
    return ConfigureStatus::oversteer_limit;
  }
  vehicle_ = vehicle;
  params_ = params;
  table_ = table;
  centre_ = CentreLineEstimator(params.lane_width_default_m, params.lane_width_min_m, params.lane_width_max_m);
  angle_loop_.configure(params.angle_loop_kp, params.angle_loop_ki_per_s, params.angle_loop_integrator_limit_rad);
  return_path_.configure(ReturnPathLimits{params.return_path_max_speed_mps, params.return_path_max_accel_mps2,
                                          params.return_path_max_jerk_mps3});
  supervisor_.configure(params);
  configured_ = true;
  reset();
  return ConfigureStatus::ok;
}

void Controller::reset() noexcept {
  have_time_ = false;
  last_time_s_ = 0.0;
  odometry_.reset();
  left_track_.reset();
  right_track_.reset();
  centre_.reset();
  held_centre_ = HeldCentre{};
  lane_lost_time_s_ = 0.0;
  speed_mps_ = 0.0;
  yaw_rate_rps_ = 0.0;
  swa_meas_rad_ = 0.0;
  angle_loop_.reset();
  return_path_.start(0.0, 0.0, 0.0);
  supervisor_.reset();
  prev_cmd_rad_ = 0.0;
  integral_rad_ = 0.0;
  ramp_target_rad_ = 0.0;
}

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
  }
  return 0.0;
}

void Controller::step(const Inputs& in, Outputs& out) noexcept {
  out = Outputs{};
  if (!configured_) {
    out.mode = Mode::fault;
    out.fault_bits = fault_bit::fault_latched;
    return;
  }
  const ControllerParams& p = params_;
  std::uint16_t bits = 0;

  bool time_ok = false;
  const double dt = update_time(in.time_s, time_ok);
  if (!time_ok) bits |= fault_bit::time_invalid;

  // 1. Validation: only checked values reach the state; otherwise the last valid one is kept.
  const CheckedInputs c = check_inputs(in, vehicle_, p);
  bits |= c.fault_bits;
  if (c.speed_ok) speed_mps_ = c.speed_mps;
  if (c.yaw_rate_ok) yaw_rate_rps_ = c.yaw_rate_rps;
  if (c.eps_ok) swa_meas_rad_ = c.swa_meas_rad;

  // 2. Dead reckoning: pose from speed and yaw rate; each line moved from its frame's pose to the current one.
  // The body slides sideways in a turn (steady-state sideslip at the curvature r / v, written without the division
  // so that it holds down to standstill): dead reckoning along the x axis alone drifts a held line by v dt beta.
  if (std::isfinite(in.time_s)) {
    const double vy = steady_state_sideslip_factor_m(vehicle_, speed_mps_) * yaw_rate_rps_;
    odometry_.advance(in.time_s, dt, speed_mps_, yaw_rate_rps_, vy);
  }
  LanePolynomial left_now;
  LanePolynomial right_now;
  const LaneFilterParams filter{p.lane_filter_gain, p.lane_filter_reset_m, p.dead_reckoning_max_heading_change_rad};
  const bool left_ok = left_track_.update(c.left, odometry_, filter, left_now);
  const bool right_ok = right_track_.update(c.right, odometry_, filter, right_now);
  if (!left_ok) bits |= fault_bit::lane_left_invalid;
  if (!right_ok) bits |= fault_bit::lane_right_invalid;

  // 3. Centre line; when no line is usable, the last centre is dead-reckoned for at most lane_hold_time_s.
  const CentreLine centre = centre_.update(left_ok ? &left_now : nullptr, right_ok ? &right_now : nullptr);
  const bool lane_available = centre.source != CentreSource::none;
  LanePolynomial centre_poly;
  bool have_centre = false;
  if (lane_available) {
    lane_lost_time_s_ = 0.0;
    held_centre_ = HeldCentre{true, centre.poly, odometry_.pose()};
    centre_poly = centre.poly;
    have_centre = true;
    if (centre.source != CentreSource::both) bits |= fault_bit::lane_degraded;
  } else {
    lane_lost_time_s_ += dt;
    bits |= fault_bit::lane_lost;
    if (held_centre_.valid && lane_lost_time_s_ <= p.lane_hold_time_s) {
      have_centre = move_polynomial(held_centre_.poly, relative_pose(held_centre_.anchor, odometry_.pose()),
                                    p.dead_reckoning_max_heading_change_rad, centre_poly);
    }
  }
  const bool hold_expired = !lane_available && lane_lost_time_s_ > p.lane_hold_time_s;

  // 4. Target and error; 5. gains and feedforward.
  LaneError err;
  bool target_valid = false;
  if (have_centre) {
    // Vy from the steady-state sideslip at the curvature being followed: the centre line's plus the return
    // path's (see steady_state.hpp for why not from the yaw rate).
    const double v_ref = std::max(speed_mps_, 1.0);
    const double kappa_followed =
        centre_poly.curvature(speed_mps_ * p.preview_time_s) + return_path_.accel_mps2() / (v_ref * v_ref);
    const double vy = steady_state_lateral_velocity_mps(vehicle_, kappa_followed, speed_mps_);
    target_valid = compute_lane_error(centre_poly, speed_mps_, vy, yaw_rate_rps_, p.preview_time_s, err);
  }
  const Gain k = table_.lookup(speed_mps_);
  double delta_fb = 0.0;
  double delta_ff = 0.0;
  double tracking_offset_m = 0.0;
  if (target_valid) {
    // The LQR tracks the return path, not the centre itself: outside ACTIVE (so also on the engage cycle) and after
    // a jump of the error the path restarts where the vehicle is. Path heading r'/v and curvature r''/v^2 (small
    // angles) shift the heading error and the curvature the feedforward cancels.
    if (!p.return_path_enabled) {
      return_path_.start(0.0, 0.0, 0.0);
    } else if (supervisor_.mode() != Mode::active ||
               !(std::fabs(err.e(0) - return_path_.offset_m()) <= p.return_path_reanchor_m)) {
      return_path_.start(err.e(0), err.e(1), 0.0);
    }
    const double v_ref = std::max(speed_mps_, 1.0);
    Vec4 tracking = err.e;
    tracking(0) -= return_path_.offset_m();
    tracking(1) -= return_path_.rate_mps();
    tracking(2) -= return_path_.rate_mps() / v_ref;
    tracking(3) -= return_path_.accel_mps2() / v_ref;
    tracking_offset_m = tracking(0);
    delta_fb = -(k * tracking).value();
    const double kappa = err.curvature_per_m + return_path_.accel_mps2() / (v_ref * v_ref);
    if (p.feedforward_enabled) delta_ff = feedforward_front_angle_rad(vehicle_, k, speed_mps_, kappa);
  }
  const bool internal_ok = std::isfinite(delta_fb) && std::isfinite(delta_ff) && k.allFinite();
  if (!internal_ok) bits |= fault_bit::internal_non_finite;
  const SteeringLimits lim = steering_limits(vehicle_, p, speed_mps_);

  // 6. Supervisor.
  SupervisorInputs s;
  s.request_on = c.request_on;
  s.fault = c.e2e_failure || (c.eps_ok && c.eps_state == EpsState::fault) || !internal_ok;
  s.signals_ok = c.speed_ok && c.yaw_rate_ok && c.eps_ok && time_ok;
  s.speed_in_range = c.speed_ok && c.speed_mps >= p.engage_speed_min_mps && c.speed_mps <= p.speed_max_mps;
  s.eps_ready = c.eps_ok && c.eps_state == EpsState::ready;
  s.lane_available = lane_available;
  s.lane_hold_expired = hold_expired;
  s.target_valid = target_valid;
  s.driver_torque_high = c.eps_ok && std::fabs(c.driver_torque_nm) >= p.driver_override_torque_nm;
  s.driver_hands_light = c.eps_ok && std::fabs(c.driver_torque_nm) <= p.engage_max_driver_torque_nm;
  s.swa_within_limit = c.eps_ok && std::fabs(c.swa_meas_rad) <= lim.angle_rad;
  // The supervisor's mode is still last cycle's final one here: RAMP_OUT already running compares with its target.
  const bool was_ramping = supervisor_.mode() == Mode::ramp_out;
  s.ramp_agrees = std::fabs(prev_cmd_rad_ - (was_ramping ? ramp_target_rad_ : swa_meas_rad_)) <= p.ramp_out_agree_rad;
  s.dt_s = dt;
  Mode mode = supervisor_.step(s);
  if (supervisor_.override_detected()) bits |= fault_bit::driver_override;

  // 7. Steering chain. Outside ACTIVE/RAMP_OUT the command is the measured angle (clamped, so that no frame on the
  // bus ever carries an out-of-limit command) and the request bit is off.
  const double meas_clamped = std::clamp(swa_meas_rad_, -lim.angle_rad, lim.angle_rad);
  // RAMP_OUT takes the command to the angle the wheel had when it began, not to the angle measured each cycle: a
  // driver who keeps turning would otherwise be followed (the EPS moves the wheel to the command plus whatever the
  // driver adds, the command follows the wheel, and so on until the angle limit).
  if (mode == Mode::ramp_out && !was_ramping) ramp_target_rad_ = meas_clamped;
  const double swa_ref = (delta_fb + delta_ff + (target_valid ? integral_rad_ : 0.0)) * vehicle_.steering_ratio;
  double cmd = meas_clamped;
  bool request = false;
  if (mode == Mode::active || mode == Mode::ramp_out) {
    if (supervisor_.engaged()) {  // bumpless: start from where the wheel is, with empty integrals
      prev_cmd_rad_ = meas_clamped;
      angle_loop_.reset();
    }
    const double u = mode == Mode::active
                         ? angle_loop_.command(swa_ref, swa_meas_rad_)
                         : rate_limit(prev_cmd_rad_, ramp_target_rad_, p.ramp_out_rate_rad_s * dt);
    const LimitedCommand lc = limit_command(u, prev_cmd_rad_, lim, dt);
    if (lc.angle_limited || lc.rate_limited) bits |= fault_bit::limit_active;
    if (!std::isfinite(lc.swa_rad)) {
      bits |= fault_bit::internal_non_finite;
      supervisor_.enter_fault();
    } else if (lc.conflict) {
      // Speed rose so fast that the angle limit shrank by more than one rate step: both limits cannot hold while
      // steering, so the wheel is handed back (the request bit drops) instead of breaking either.
      bits |= fault_bit::limit_conflict;
      supervisor_.abort_to_standby();
    } else {
      if (mode == Mode::active) angle_loop_.update(swa_ref, swa_meas_rad_, u, lc.swa_rad, dt);
      cmd = lc.swa_rad;
      request = true;
      // Integral action: only while tracking (inside the band, so transients and return paths are the LQR's own)
      // and while neither limit is cutting the command (it would only wind up).
      if (mode == Mode::active && p.integral_time_s > 0.0 && target_valid && !lc.angle_limited &&
          !lc.rate_limited && std::fabs(tracking_offset_m) <= p.integral_band_m) {
        const double next = integral_rad_ - k(0) * tracking_offset_m * dt / p.integral_time_s;
        if (std::isfinite(next)) integral_rad_ = std::clamp(next, -p.integral_limit_rad, p.integral_limit_rad);
      }
    }
    mode = supervisor_.mode();
  }
  if (mode != Mode::active) integral_rad_ = 0.0;  // each engagement starts from the model alone
  prev_cmd_rad_ = cmd;
  if (mode == Mode::active && p.return_path_enabled) return_path_.step(dt);

  if (mode == Mode::fault) bits |= fault_bit::fault_latched;
  out.swa_cmd_deg = cmd * kDegPerRad;
  out.steer_request = request;
  out.mode = mode;
  out.fault_bits = bits;

  Diagnostics& d = out.diag;
  if (target_valid) {
    d.e_d_m = err.e(0);
    d.e_d_dot_mps = err.e(1);
    d.e_phi_rad = err.e(2);
    d.e_phi_dot_rps = err.e(3);
    d.curvature_per_m = err.curvature_per_m;
  }
  d.delta_fb_rad = internal_ok ? delta_fb : 0.0;
  d.delta_ff_rad = internal_ok ? delta_ff : 0.0;
  d.delta_int_rad = integral_rad_;
  if (k.allFinite()) {
    for (int i = 0; i < 4; ++i) d.k[static_cast<std::size_t>(i)] = k(i);
  }
  d.swa_ref_deg = internal_ok ? swa_ref * kDegPerRad : 0.0;
  d.swa_limit_deg = lim.angle_rad * kDegPerRad;
  d.swa_rate_limit_deg_s = lim.rate_rad_s * kDegPerRad;
  d.speed_used_mps = speed_mps_;
  d.dt_s = dt;
  d.lane_width_m = centre_.lane_width_m();
  d.lane_lost_time_s = lane_lost_time_s_;
  d.return_path_offset_m = return_path_.offset_m();
  d.target_valid = target_valid;
}

}  // namespace latctl::core
