// EPS servo: theta_dd = wn^2 (ref - theta) - 2 zeta wn theta_d, with the velocity held inside the motor's speed
// limit (no wind-up past it) and the angle inside the end stops; RK4 over each plant step.
#include "latctl/plant/eps.hpp"

#include <algorithm>
#include <cmath>

#include "latctl/core/types.hpp"

namespace latctl::plant {

EpsActuator::EpsActuator(const EpsParams& params, double initial_swa_rad)
    : params_(params),
      omega_n_(2.0 * core::kPi * params.natural_frequency_hz),
      hold_(initial_swa_rad),
      reference_(initial_swa_rad),
      angle_(initial_swa_rad) {}

void EpsActuator::command(double t_s, double swa_cmd_rad, bool request) {
  if (!std::isfinite(swa_cmd_rad) || !std::isfinite(t_s)) return;
  pending_.push_back({t_s + params_.transport_delay_s, swa_cmd_rad, request});
}

void EpsActuator::step(double t_s, double dt_s, double driver_torque_nm, EpsState state) {
  // Commands whose delay has elapsed by the start of this step (the 1 kHz grid quantises the delay to the step).
  constexpr double kTimeEps_s = 1e-9;
  while (!pending_.empty() && pending_.front().apply_at_s <= t_s + kTimeEps_s) {
    cmd_ = pending_.front().swa_rad;
    request_ = pending_.front().request;
    pending_.pop_front();
  }
  const bool follow = request_ && state == EpsState::kReady;
  // Hands take over where the wheel is: the hold is the hands' own position, so the driver's deflection (added
  // below, as while following) is not counted twice.
  if (following_ && !follow) hold_ = angle_ - params_.driver_compliance_rad_per_nm * driver_torque_nm;
  following_ = follow;
  const double limit = params_.max_swa_rad;
  // The servo closes its loop on its own (offset) sensor: measured = cmd means true = cmd - offset.
  const double target = following_ ? std::clamp(cmd_ - params_.angle_sensor_offset_rad, -limit, limit) : hold_;
  reference_ = target + params_.driver_compliance_rad_per_nm * driver_torque_nm;

  const double wn2 = omega_n_ * omega_n_;
  const double c = 2.0 * params_.damping_ratio * omega_n_;
  const double vmax = params_.max_swa_rate_rad_s;
  // Velocity state w is kept in [-vmax, vmax]; at the limit, acceleration that would push past it is dropped.
  auto accel = [&](double th, double w) {
    const double a = wn2 * (reference_ - th) - c * w;
    if ((w >= vmax && a > 0.0) || (w <= -vmax && a < 0.0)) return 0.0;
    return a;
  };
  auto clamp_rate = [&](double w) { return std::clamp(w, -vmax, vmax); };
  const double th0 = angle_;
  const double w0 = rate_;
  const double h = dt_s;
  const double k1t = w0;
  const double k1w = accel(th0, w0);
  const double w2 = clamp_rate(w0 + 0.5 * h * k1w);
  const double k2t = w2;
  const double k2w = accel(th0 + 0.5 * h * k1t, w2);
  const double w3 = clamp_rate(w0 + 0.5 * h * k2w);
  const double k3t = w3;
  const double k3w = accel(th0 + 0.5 * h * k2t, w3);
  const double w4 = clamp_rate(w0 + h * k3w);
  const double k4t = w4;
  const double k4w = accel(th0 + h * k3t, w4);
  double th = th0 + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
  double w = clamp_rate(w0 + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w));
  // End stops: the rack stops dead.
  if (th > limit) {
    th = limit;
    w = std::min(w, 0.0);
  } else if (th < -limit) {
    th = -limit;
    w = std::max(w, 0.0);
  }
  angle_ = th;
  rate_ = w;
}

}  // namespace latctl::plant
