// The baseline pipeline. Stage order, supervisor inputs and the steering chain follow core::Controller::step
// (firmware/core/src/controller.cpp) line for line except where the law replaces the LQR; a test runs both on the
// same input streams and compares their modes and limits (tests/tools/sim_baseline_test.cpp).
#include "latctl/sim/baseline_controller.hpp"

#include <algorithm>
#include <cmath>

#include "latctl/core/command_limiter.hpp"
#include "latctl/core/dead_reckoning.hpp"
#include "latctl/core/input_validation.hpp"
#include "latctl/core/steady_state.hpp"
#include "latctl/core/steering_limits.hpp"
#include "latctl/core/types.hpp"

namespace latctl::sim {

namespace {

bool positive(double v) noexcept { return std::isfinite(v) && v > 0.0; }

}  // namespace

bool BaselineController::configure(const core::VehicleParams& v, const core::ControllerParams& params,
                                   std::unique_ptr<ControlLaw> law) {
  configured_ = false;
  const bool vehicle_ok = positive(v.mass_kg) && positive(v.yaw_inertia_kgm2) && positive(v.lf_m) &&
                          positive(v.lr_m) && positive(v.cf_axle_n_per_rad) && positive(v.cr_axle_n_per_rad) &&
                          positive(v.steering_ratio) && positive(v.max_swa_rad) && positive(v.max_swa_rate_rad_s);
  if (!vehicle_ok || core::first_invalid_field(params) != nullptr || !law) return false;
  vehicle_ = v;
  params_ = params;
  law_ = std::move(law);
  centre_ = core::CentreLineEstimator(params.lane_width_default_m, params.lane_width_min_m, params.lane_width_max_m);
  supervisor_.configure(params);
  configured_ = true;
  reset();
  return true;
}

void BaselineController::reset() noexcept {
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
  supervisor_.reset();
  prev_cmd_rad_ = 0.0;
  ramp_target_rad_ = 0.0;
  if (law_) law_->reset();
}

double BaselineController::update_time(double time_s, bool& time_ok) noexcept {
  time_ok = true;
  if (!std::isfinite(time_s)) {
    time_ok = false;
    return 0.0;
  }
  if (!have_time_) {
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
    last_time_s_ = time_s;
    return params_.max_dt_s;
  }
  if (raw < 0.0) {
    last_time_s_ = time_s;
    odometry_.clear_history();
    left_track_.reset();
    right_track_.reset();
  }
  return 0.0;
}

void BaselineController::step(const core::Inputs& in, core::Outputs& out) {
  using core::fault_bit::driver_override;
  using core::Mode;
  namespace fb = core::fault_bit;
  out = core::Outputs{};
  if (!configured_) {
    out.mode = Mode::fault;
    out.fault_bits = fb::fault_latched;
    return;
  }
  const core::ControllerParams& p = params_;
  std::uint16_t bits = 0;

  bool time_ok = false;
  const double dt = update_time(in.time_s, time_ok);
  if (!time_ok) bits |= fb::time_invalid;

  const core::CheckedInputs c = core::check_inputs(in, vehicle_, p);
  bits |= c.fault_bits;
  if (c.speed_ok) speed_mps_ = c.speed_mps;
  if (c.yaw_rate_ok) yaw_rate_rps_ = c.yaw_rate_rps;
  if (c.eps_ok) swa_meas_rad_ = c.swa_meas_rad;

  if (std::isfinite(in.time_s)) {
    const double vy = core::steady_state_sideslip_factor_m(vehicle_, speed_mps_) * yaw_rate_rps_;
    odometry_.advance(in.time_s, dt, speed_mps_, yaw_rate_rps_, vy);
  }
  core::LanePolynomial left_now;
  core::LanePolynomial right_now;
  // The same lane filter as latctl's controller: every law sees the same lane input.
  const core::LaneFilterParams filter{p.lane_filter_gain, p.lane_filter_reset_m, p.dead_reckoning_max_heading_change_rad};
  const bool left_ok = left_track_.update(c.left, odometry_, filter, left_now);
  const bool right_ok = right_track_.update(c.right, odometry_, filter, right_now);
  if (!left_ok) bits |= fb::lane_left_invalid;
  if (!right_ok) bits |= fb::lane_right_invalid;

  const core::CentreLine centre = centre_.update(left_ok ? &left_now : nullptr, right_ok ? &right_now : nullptr);
  const bool lane_available = centre.source != core::CentreSource::none;
  core::LanePolynomial centre_poly;
  bool have_centre = false;
  if (lane_available) {
    lane_lost_time_s_ = 0.0;
    held_centre_ = HeldCentre{true, centre.poly, odometry_.pose()};
    centre_poly = centre.poly;
    have_centre = true;
    if (centre.source != core::CentreSource::both) bits |= fb::lane_degraded;
  } else {
    lane_lost_time_s_ += dt;
    bits |= fb::lane_lost;
    if (held_centre_.valid && lane_lost_time_s_ <= p.lane_hold_time_s) {
      have_centre = core::move_polynomial(held_centre_.poly, core::relative_pose(held_centre_.anchor, odometry_.pose()),
                                          p.dead_reckoning_max_heading_change_rad, centre_poly);
    }
  }
  const bool hold_expired = !lane_available && lane_lost_time_s_ > p.lane_hold_time_s;

  // The law (this is all that differs from the firmware).
  LawInput li;
  li.dt_s = dt;
  li.speed_mps = speed_mps_;
  li.yaw_rate_rps = yaw_rate_rps_;
  li.centre = have_centre ? &centre_poly : nullptr;
  const LawOutput law = law_->compute(li);
  const bool target_valid = have_centre && law.valid;
  const double delta = target_valid ? law.delta_rad : 0.0;
  const bool internal_ok = std::isfinite(delta) && law.k.allFinite();
  if (!internal_ok) bits |= fb::internal_non_finite;
  const core::SteeringLimits lim = core::steering_limits(vehicle_, p, speed_mps_);

  core::SupervisorInputs s;
  s.request_on = c.request_on;
  s.fault = c.e2e_failure || (c.eps_ok && c.eps_state == core::EpsState::fault) || !internal_ok;
  s.signals_ok = c.speed_ok && c.yaw_rate_ok && c.eps_ok && time_ok;
  s.speed_in_range = c.speed_ok && c.speed_mps >= p.engage_speed_min_mps && c.speed_mps <= p.speed_max_mps;
  s.eps_ready = c.eps_ok && c.eps_state == core::EpsState::ready;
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
  if (supervisor_.override_detected()) bits |= driver_override;

  const double meas_clamped = std::clamp(swa_meas_rad_, -lim.angle_rad, lim.angle_rad);
  if (mode == Mode::ramp_out && !was_ramping) ramp_target_rad_ = meas_clamped;  // as the firmware: see controller.cpp
  const double swa_ref = delta * vehicle_.steering_ratio;
  double cmd = meas_clamped;
  bool request = false;
  if (mode == Mode::active || mode == Mode::ramp_out) {
    if (supervisor_.engaged()) {
      prev_cmd_rad_ = meas_clamped;
      law_->reset();
    }
    const double u =
        mode == Mode::active ? swa_ref : core::rate_limit(prev_cmd_rad_, ramp_target_rad_, p.ramp_out_rate_rad_s * dt);
    const core::LimitedCommand lc = core::limit_command(u, prev_cmd_rad_, lim, dt);
    if (lc.angle_limited || lc.rate_limited) bits |= fb::limit_active;
    if (!std::isfinite(lc.swa_rad)) {
      bits |= fb::internal_non_finite;
      supervisor_.enter_fault();
    } else if (lc.conflict) {
      bits |= fb::limit_conflict;
      supervisor_.abort_to_standby();
    } else {
      cmd = lc.swa_rad;
      request = true;
    }
    mode = supervisor_.mode();
  }
  prev_cmd_rad_ = cmd;

  if (mode == Mode::fault) bits |= fb::fault_latched;
  out.swa_cmd_deg = cmd * core::kDegPerRad;
  out.steer_request = request;
  out.mode = mode;
  out.fault_bits = bits;

  core::Diagnostics& d = out.diag;
  if (target_valid) {
    d.e_d_m = law.e_d_m;
    d.e_phi_rad = law.e_phi_rad;
    d.curvature_per_m = law.curvature_per_m;
  }
  d.delta_fb_rad = internal_ok ? delta - law.delta_ff_rad : 0.0;
  d.delta_ff_rad = internal_ok ? law.delta_ff_rad : 0.0;
  for (int i = 0; i < 4; ++i) d.k[static_cast<std::size_t>(i)] = law.k(i);
  d.swa_ref_deg = internal_ok ? swa_ref * core::kDegPerRad : 0.0;
  d.swa_limit_deg = lim.angle_rad * core::kDegPerRad;
  d.swa_rate_limit_deg_s = lim.rate_rad_s * core::kDegPerRad;
  d.speed_used_mps = speed_mps_;
  d.dt_s = dt;
  d.lane_width_m = centre_.lane_width_m();
  d.lane_lost_time_s = lane_lost_time_s_;
  d.target_valid = target_valid;
}

}  // namespace latctl::sim
