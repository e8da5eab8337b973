// The LQR law: preview error -> gains -> return path -> feedback + feedforward + integral -> inner angle loop.
// Nothing here allocates, throws or reads a clock.
#include "latctl/core/lqr_law.hpp"

#include <algorithm>
#include <cmath>

#include "latctl/core/feedforward.hpp"
#include "latctl/core/steady_state.hpp"

namespace latctl::core {

namespace {

// Two periods that are the same number written twice (0.01 from the table, 0.01 from [controller]) compare equal;
// anything else is a different design.
bool same_period(double a, double b) noexcept { return std::isfinite(a) && a > 0.0 && std::fabs(a - b) <= 1e-9 * b; }

}  // namespace

ConfigureStatus LqrLaw::configure(const VehicleParams& vehicle, const ControllerParams& params,
                                  const GainTable& table) noexcept {
  if (!table.valid()) return ConfigureStatus::kBadGainTable;
  if (!same_period(table.identity().period_s, params.nominal_period_s)) return ConfigureStatus::kPeriodMismatch;
  vehicle_ = vehicle;
  params_ = params;
  table_ = table;
  angle_loop_.configure(params.angle_loop_kp, params.angle_loop_ki_per_s, params.angle_loop_integrator_limit_rad);
  return_path_.configure(ReturnPathLimits{params.return_path_max_speed_mps, params.return_path_max_accel_mps2,
                                          params.return_path_max_jerk_mps3});
  reset();
  return ConfigureStatus::kOk;
}

void LqrLaw::reset() noexcept {
  return_path_.start(0.0, 0.0, 0.0);
  angle_loop_.reset();
  integral_rad_ = 0.0;
  swa_ref_filtered_rad_ = 0.0;
  err_ = LaneError{};
  k_ = Gain::Zero();
  target_valid_ = false;
  finite_ = true;
  delta_fb_rad_ = 0.0;
  delta_ff_rad_ = 0.0;
  tracking_offset_m_ = 0.0;
  swa_ref_rad_ = 0.0;
  swa_meas_rad_ = 0.0;
}

// The error at the preview point. Vy from the steady-state sideslip at the curvature being followed: the centre
// line's plus the return path's (see steady_state.hpp for why not from the yaw rate).
bool LqrLaw::preview_error(const LawInput& in, LaneError& err) const noexcept {
  if (in.centre == nullptr) return false;
  const double v_ref = std::max(in.speed_mps, 1.0);
  const double kappa_followed =
      in.centre->curvature(in.speed_mps * params_.preview_time_s) + return_path_.accel_mps2() / (v_ref * v_ref);
  const double vy =
      in.estimated ? in.vy_mps : steady_state_lateral_velocity_mps(vehicle_, kappa_followed, in.speed_mps);
  return compute_lane_error(*in.centre, in.speed_mps, vy, in.yaw_rate_rad_s, params_.preview_time_s, err);
}

// The LQR tracks the return path, not the centre itself: outside ACTIVE (so also on the engage cycle) and after a
// jump of the error the path restarts where the vehicle is.
void LqrLaw::follow_return_path(const LawInput& in) noexcept {
  if (!params_.return_path_enabled) {
    return_path_.start(0.0, 0.0, 0.0);
  } else if (in.previous_mode != Mode::kActive ||
             !(std::fabs(err_.e(0) - return_path_.offset_m()) <= params_.return_path_reanchor_m)) {
    return_path_.start(err_.e(0), err_.e(1), 0.0);
  }
}

LawReference LqrLaw::compute(const LawInput& in) noexcept {
  target_valid_ = preview_error(in, err_);  // err_ is read only while target_valid_
  k_ = table_.lookup(in.speed_mps);
  delta_fb_rad_ = 0.0;
  delta_ff_rad_ = 0.0;
  tracking_offset_m_ = 0.0;
  if (target_valid_) {
    follow_return_path(in);
    // Path heading r'/v and curvature r''/v^2 (small angles) shift the heading error and the curvature the
    // feedforward cancels.
    const double v_ref = std::max(in.speed_mps, 1.0);
    Vec4 tracking = err_.e;
    tracking(0) -= return_path_.offset_m();
    tracking(1) -= return_path_.rate_mps();
    tracking(2) -= return_path_.rate_mps() / v_ref;
    tracking(3) -= return_path_.accel_mps2() / v_ref;
    tracking_offset_m_ = tracking(0);
    delta_fb_rad_ = -(k_ * tracking).value();
    const double kappa = err_.curvature_per_m + return_path_.accel_mps2() / (v_ref * v_ref);
    if (params_.feedforward_enabled) delta_ff_rad_ = feedforward_front_angle_rad(vehicle_, k_, in.speed_mps, kappa);
  }
  finite_ = std::isfinite(delta_fb_rad_) && std::isfinite(delta_ff_rad_) && k_.allFinite();
  swa_ref_rad_ = (delta_fb_rad_ + delta_ff_rad_ + (target_valid_ ? integral_rad_ : 0.0)) * vehicle_.steering_ratio;
  // The sensor reads the wheel's angle plus its offset: the angle loop must aim that much further.
  // Bounded like the integral: an estimate beyond estimator_offset_limit_deg is not believed that far.
  if (target_valid_ && in.estimated && params_.estimator_offset_feedforward) {
    swa_ref_rad_ +=
        std::clamp(in.swa_offset_rad, -params_.estimator_offset_limit_rad, params_.estimator_offset_limit_rad);
  }
  filter_reference(in);
  swa_meas_rad_ = in.swa_meas_rad;
  return LawReference{target_valid_, finite_, angle_loop_.command(swa_ref_rad_, swa_meas_rad_)};
}

// The reference through a first-order low-pass, exact for a reference held over the step:
// y += (u - y)(1 - e^(-dt/tau)). The filter starts at the reference on the engage cycle, so the command starts where
// it would without it and the engagement stays bumpless. A cycle without a target, or with a non-finite reference
// (the limiter keeps it non-finite and the controller faults on it), passes the reference through and leaves the
// state alone.
void LqrLaw::filter_reference(const LawInput& in) noexcept {
  const double tau = params_.reference_filter_time_s;
  if (!(tau > 0.0) || !target_valid_ || !std::isfinite(swa_ref_rad_)) return;
  if (in.previous_mode != Mode::kActive) {
    swa_ref_filtered_rad_ = swa_ref_rad_;
    return;
  }
  const double dt = std::max(in.dt_s, 0.0);
  swa_ref_filtered_rad_ += (swa_ref_rad_ - swa_ref_filtered_rad_) * -std::expm1(-dt / tau);
  swa_ref_rad_ = swa_ref_filtered_rad_;
}

// Integral action: only while tracking (inside the band, so transients and return paths are the LQR's own) and
// while neither limit is cutting the command (it would only wind up).
void LqrLaw::integrate(const LawFeedback& fb) noexcept {
  const LimitedCommand& lc = fb.limited;
  if (params_.integral_time_s > 0.0 && target_valid_ && !lc.angle_limited && !lc.rate_limited &&
      std::fabs(tracking_offset_m_) <= params_.integral_band_m) {
    const double next = integral_rad_ - k_(0) * tracking_offset_m_ * fb.dt_s / params_.integral_time_s;
    if (std::isfinite(next)) integral_rad_ = std::clamp(next, -params_.integral_limit_rad, params_.integral_limit_rad);
  }
}

void LqrLaw::after_limit(const LawFeedback& fb, Diagnostics& d) noexcept {
  if (fb.sent && fb.mode == Mode::kActive) {
    angle_loop_.update(swa_ref_rad_, swa_meas_rad_, fb.u_rad, fb.limited.swa_rad, fb.dt_s);
    integrate(fb);
  }
  if (fb.mode != Mode::kActive) {
    // Each engagement starts from the model alone: no integral action, an empty angle loop (bumpless).
    integral_rad_ = 0.0;
    angle_loop_.reset();
  }
  if (fb.mode == Mode::kActive && params_.return_path_enabled) return_path_.step(fb.dt_s);

  if (target_valid_) {
    d.e_d_m = err_.e(0);
    d.e_d_dot_mps = err_.e(1);
    d.e_phi_rad = err_.e(2);
    d.e_phi_dot_rad_s = err_.e(3);
    d.curvature_per_m = err_.curvature_per_m;
  }
  d.delta_fb_rad = finite_ ? delta_fb_rad_ : 0.0;
  d.delta_ff_rad = finite_ ? delta_ff_rad_ : 0.0;
  d.delta_int_rad = integral_rad_;
  if (k_.allFinite()) {
    for (int i = 0; i < 4; ++i) d.k[static_cast<std::size_t>(i)] = k_(i);
  }
  d.swa_ref_deg = finite_ ? swa_ref_rad_ * kDegPerRad : 0.0;
  d.return_path_offset_m = return_path_.offset_m();
}

}  // namespace latctl::core
