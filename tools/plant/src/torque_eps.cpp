// Torque-mode EPS: the delayed command, the motor lag (exact for a command held over the step) and RK4 on the
// wheel's inertia, with the motor torque following its exponential inside the step and the end stops after it.
#include "latctl/plant/torque_eps.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "latctl/core/types.hpp"

namespace latctl::plant {

double torque_eps_fastest_rate_per_s(const TorqueEpsParams& p, double front_cornering_stiffness_n_per_rad) noexcept {
  const double trail = p.pneumatic_trail_m + p.mechanical_trail_m;
  const double k_align = trail * front_cornering_stiffness_n_per_rad / (p.steering_ratio * p.steering_ratio);
  const double c = p.damping_nm_s_per_rad + p.hands_damping_nm_s_per_rad;
  return c / p.inertia_kgm2 + std::sqrt((p.hands_stiffness_nm_per_rad + k_align) / p.inertia_kgm2);
}

TorqueEps::TorqueEps(const TorqueEpsParams& params, double initial_swa_rad)
    : params_(params), hands_swa_(initial_swa_rad), angle_(initial_swa_rad) {
  const TorqueEpsParams& p = params_;
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(p.inertia_kgm2) || !positive(p.steering_ratio) || !positive(p.motor_bandwidth_hz) ||
      !positive(p.full_command_torque_nm) || !positive(p.max_swa_rad)) {
    throw std::invalid_argument(
        "torque EPS: inertia, steering ratio, motor bandwidth, full command torque and end "
        "stops must be finite and > 0");
  }
  if (!non_negative(p.damping_nm_s_per_rad) || !non_negative(p.hands_stiffness_nm_per_rad) ||
      !non_negative(p.hands_damping_nm_s_per_rad) || !non_negative(p.pneumatic_trail_m) ||
      !non_negative(p.mechanical_trail_m) || !non_negative(p.transport_delay_s) ||
      !std::isfinite(p.angle_sensor_offset_rad)) {
    throw std::invalid_argument("torque EPS: dampings, stiffness, trails and delay must be finite and >= 0");
  }
  tau_s_ = 1.0 / (2.0 * core::kPi * p.motor_bandwidth_hz);
}

void TorqueEps::command(double t_s, double u, bool request) {
  if (!std::isfinite(u) || !std::isfinite(t_s)) return;
  pending_.push_back({t_s + params_.transport_delay_s, std::clamp(u, -1.0, 1.0), request});
}

double TorqueEps::aligning_torque_nm(double front_lateral_force_n) const noexcept {
  // ISO 8855: the lateral force (+ left) acts at the trail behind the steering axis, so its moment about the
  // (upward) steering axis is -trail * F: a leftward force on a wheel steered left (+ slip) turns it back right.
  // The rack and the steering gear divide it by the steering ratio on its way to the wheel.
  return -(params_.pneumatic_trail_m + params_.mechanical_trail_m) * front_lateral_force_n / params_.steering_ratio;
}

void TorqueEps::step(double t_s, double dt_s, double driver_torque_nm, EpsState state, double front_lateral_force_n) {
  // Commands whose delay has elapsed by the start of this step (the grid quantises the delay to the step).
  constexpr double kTimeEps_s = 1e-9;
  while (!pending_.empty() && pending_.front().apply_at_s <= t_s + kTimeEps_s) {
    u_ = pending_.front().u;
    request_ = pending_.front().request;
    pending_.pop_front();
  }
  const bool follow = request_ && state == EpsState::kReady;
  // The driver's hands take over where the wheel is when the EPS stops steering (as the angle EPS's hold does):
  // they hold it there, rather than pull it back to where they held it before.
  if (following_ && !follow) hands_swa_ = angle_;
  following_ = follow;
  const double target = following_ ? u_ * params_.full_command_torque_nm : 0.0;
  // A fault opens the motor's power stage: its torque is gone at once. A dropped request only sets the target to
  // zero, and the current loop lets the torque fall with its own lag.
  if (state == EpsState::kFault) motor_nm_ = 0.0;
  const double m0 = motor_nm_;
  const double m_mid = target + (m0 - target) * std::exp(-0.5 * dt_s / tau_s_);
  const double m1 = target + (m0 - target) * std::exp(-dt_s / tau_s_);

  const TorqueEpsParams& p = params_;
  const double external = driver_torque_nm + aligning_torque_nm(front_lateral_force_n);
  const double k = p.hands_stiffness_nm_per_rad;
  const double c = p.damping_nm_s_per_rad + p.hands_damping_nm_s_per_rad;
  const double inv_j = 1.0 / p.inertia_kgm2;
  auto accel = [&](double th, double w, double motor) {
    return (motor + external - k * (th - hands_swa_) - c * w) * inv_j;
  };
  const double th0 = angle_;
  const double w0 = rate_;
  const double h = dt_s;
  const double k1t = w0;
  const double k1w = accel(th0, w0, m0);
  const double k2t = w0 + 0.5 * h * k1w;
  const double k2w = accel(th0 + 0.5 * h * k1t, k2t, m_mid);
  const double k3t = w0 + 0.5 * h * k2w;
  const double k3w = accel(th0 + 0.5 * h * k2t, k3t, m_mid);
  const double k4t = w0 + h * k3w;
  const double k4w = accel(th0 + h * k3t, k4t, m1);
  double th = th0 + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
  double w = w0 + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
  // End stops: the rack hits its stop and stays there while the net torque pushes into it (a perfectly inelastic
  // stop: the reaction torque is whatever holds the wheel there).
  const double limit = p.max_swa_rad;
  if (th > limit) {
    th = limit;
    w = std::min(w, 0.0);
  } else if (th < -limit) {
    th = -limit;
    w = std::max(w, 0.0);
  }
  angle_ = th;
  rate_ = w;
  motor_nm_ = m1;
}

}  // namespace latctl::plant
