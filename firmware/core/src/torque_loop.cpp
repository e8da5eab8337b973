// The torque inner loop (torque_loop.hpp has the law and the order of the limits).
#include "latctl/core/torque_loop.hpp"

#include <cmath>

namespace latctl::core {

namespace {

bool finite_non_negative(double v) noexcept { return std::isfinite(v) && v >= 0.0; }

double clamp(double v, double lo, double hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }

}  // namespace

bool torque_loop_params_valid(const TorqueLoopParams& p) noexcept {
  return finite_non_negative(p.kp_per_deg) && finite_non_negative(p.ki_per_deg_s) &&
         finite_non_negative(p.kd_per_deg_s) && finite_non_negative(p.integral_max) && finite_non_negative(p.max) &&
         finite_non_negative(p.rate_up_per_frame) && finite_non_negative(p.rate_down_per_frame) &&
         finite_non_negative(p.max_error_to_measured) && p.max > 0.0 && p.rate_up_per_frame > 0.0 &&
         p.rate_down_per_frame > 0.0 && p.rate_up_per_frame <= p.max && p.rate_down_per_frame <= p.max &&
         p.max_error_to_measured <= p.max;
}

TorqueWindow torque_window(const TorqueLoopParams& p, double last, double meas) noexcept {
  const double up = p.rate_up_per_frame;
  const double down = p.rate_down_per_frame;
  // Rule 3: the magnitude grows by at most `up`, shrinks by at most `down`; across zero at most `up` beyond it.
  double lo = 0.0;
  double hi = 0.0;
  if (last > 0.0) {
    hi = last + up;
    lo = last - down > -up ? last - down : -up;
  } else {
    lo = last - up;
    hi = last + down < up ? last + down : up;
  }
  TorqueWindow w;
  // Rule 2, yielding to the rate: the bound moves toward the measured torque by at most `down` per frame.
  if (p.max_error_to_measured > 0.0 && std::isfinite(meas)) {
    const double err = p.max_error_to_measured;
    const double meas_hi = meas + err > err ? meas + err : err;
    const double meas_lo = meas - err < -err ? meas - err : -err;
    const double cap_hi = meas_hi > last - down ? meas_hi : last - down;
    const double cap_lo = meas_lo < last + down ? meas_lo : last + down;
    if (cap_hi < hi) {
      hi = cap_hi;
      w.measured_binding_hi = true;
    }
    if (cap_lo > lo) {
      lo = cap_lo;
      w.measured_binding_lo = true;
    }
  }
  // Rule 1.
  w.hi = hi < p.max ? hi : p.max;
  w.lo = lo > -p.max ? lo : -p.max;
  if (w.hi < w.lo) w.hi = w.lo;  // cannot happen for valid parameters and |last| <= max; keep the interval sane
  return w;
}

bool TorqueLoop::configure(const TorqueLoopParams& params) noexcept {
  configured_ = torque_loop_params_valid(params);
  params_ = configured_ ? params : TorqueLoopParams{};
  reset();
  return configured_;
}

void TorqueLoop::reset() noexcept {
  integral_ = 0.0;
  last_ = 0.0;
}

TorqueLoopOutput TorqueLoop::step(const TorqueLoopInput& in) noexcept {
  TorqueLoopOutput out;
  const bool inputs_ok = std::isfinite(in.swa_cmd_deg) && std::isfinite(in.swa_meas_deg) &&
                         std::isfinite(in.swa_rate_meas_deg_s) && std::isfinite(in.dt_s);
  if (!configured_ || !in.request || !inputs_ok) {
    // No torque without the request (a non-finite input is no request); the next engagement starts from 0.
    reset();
    return out;
  }
  const TorqueLoopParams& p = params_;
  const double e = in.swa_cmd_deg - in.swa_meas_deg;
  const double proportional = p.kp_per_deg * e - p.kd_per_deg_s * in.swa_rate_meas_deg_s;
  const double meas = std::isfinite(in.eps_torque_meas) ? in.eps_torque_meas : 0.0;
  const TorqueWindow w = torque_window(p, last_, meas);

  // Conditional integration: the integral moves only when the output it feeds is not held by a limit in the
  // direction the error pushes it.
  const double dt = in.dt_s > 0.0 ? in.dt_s : 0.0;
  const double trial = proportional + integral_;
  const bool pushes_up = e > 0.0;
  const bool held = (pushes_up && trial >= w.hi) || (!pushes_up && trial <= w.lo);
  if (!held) integral_ = clamp(integral_ + p.ki_per_deg_s * e * dt, -p.integral_max, p.integral_max);

  out.unlimited = proportional + integral_;
  const double limited = clamp(out.unlimited, w.lo, w.hi);
  // Whole units, rounded toward the allowed side.
  double q = std::nearbyint(limited);
  if (q > w.hi) q = std::floor(w.hi);
  if (q < w.lo) q = std::ceil(w.lo);
  out.command = q;
  out.limited = limited != out.unlimited;
  out.measured_limited = (limited == w.hi && w.measured_binding_hi && out.unlimited > w.hi) ||
                         (limited == w.lo && w.measured_binding_lo && out.unlimited < w.lo);
  last_ = q;
  return out;
}

}  // namespace latctl::core
