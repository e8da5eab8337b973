// Single-track equations of motion and their RK4 integration.
#include "latctl/plant/single_track.hpp"

#include <algorithm>
#include <cmath>

#include "latctl/core/types.hpp"

namespace latctl::plant {
namespace {

// Slip angles divide by vx; below this the atan2 keeps them bounded (the kinematic mode takes over well above it).
constexpr double kSlipSpeedGuard_mps = 0.1;

VehicleState add_scaled(const VehicleState& a, const VehicleState& d, double h) noexcept {
  return {a.x_m + h * d.x_m,       a.y_m + h * d.y_m,       a.psi_rad + h * d.psi_rad,
          a.vx_mps + h * d.vx_mps, a.vy_mps + h * d.vy_mps, a.r_rad_s + h * d.r_rad_s};
}

}  // namespace

double SideLoad::gravity_lateral_mps2() const noexcept {
  // sin(atan(slope)) without the atan: slope / sqrt(1 + slope^2).
  return -core::kGravity_mps2 * bank_slope / std::sqrt(1.0 + bank_slope * bank_slope);
}

SingleTrack::SingleTrack(const core::VehicleParams& vehicle, const SingleTrackOptions& options)
    : vehicle_(vehicle), options_(options) {
  // Static weight distribution: the axle under the centre of gravity carries more. No load transfer (vx is
  // prescribed, and a single track has no roll).
  const double weight = vehicle_.mass_kg * core::kGravity_mps2;
  const double l = vehicle_.wheelbase_m();
  fzf_ = weight * vehicle_.lr_m / l;
  fzr_ = weight * vehicle_.lf_m / l;
  front_ = AxleTyre(vehicle_.cf_axle_n_per_rad, fzf_, options_.friction_coefficient, options_.shape);
  rear_ = AxleTyre(vehicle_.cr_axle_n_per_rad, fzr_, options_.friction_coefficient, options_.shape);
}

AxleForces SingleTrack::forces(const VehicleState& s, double delta_rad) const noexcept {
  AxleForces f;
  const double vx = std::max(s.vx_mps, kSlipSpeedGuard_mps);
  f.front_slip_rad = delta_rad - std::atan2(s.vy_mps + vehicle_.lf_m * s.r_rad_s, vx);
  f.rear_slip_rad = -std::atan2(s.vy_mps - vehicle_.lr_m * s.r_rad_s, vx);
  f.front_force_n = front_.force_n(f.front_slip_rad);
  f.rear_force_n = rear_.force_n(f.rear_slip_rad);
  const SideLoad& load = options_.side_load;
  f.lateral_accel_mps2 =
      (f.front_force_n * std::cos(delta_rad) + f.rear_force_n + load.crosswind_force_n) / vehicle_.mass_kg +
      load.gravity_lateral_mps2();
  return f;
}

VehicleState SingleTrack::derivative(const VehicleState& s, double delta_rad, double ax_mps2) const noexcept {
  const AxleForces f = forces(s, delta_rad);
  const double c = std::cos(s.psi_rad);
  const double sn = std::sin(s.psi_rad);
  VehicleState d;
  d.x_m = s.vx_mps * c - s.vy_mps * sn;
  d.y_m = s.vx_mps * sn + s.vy_mps * c;
  d.psi_rad = s.r_rad_s;
  d.vx_mps = ax_mps2;
  d.vy_mps = f.lateral_accel_mps2 - s.vx_mps * s.r_rad_s;
  const SideLoad& load = options_.side_load;
  d.r_rad_s = (vehicle_.lf_m * f.front_force_n * std::cos(delta_rad) - vehicle_.lr_m * f.rear_force_n +
               load.crosswind_arm_m * load.crosswind_force_n) /
              vehicle_.yaw_inertia_kgm2;
  return d;
}

VehicleState SingleTrack::kinematic_lateral(const VehicleState& s, double delta_rad) const noexcept {
  // beta = atan(lr tan(delta) / L); vy = vx tan(beta); r = V cos(beta) tan(delta) / L = vx tan(delta) / L.
  VehicleState out = s;
  const double t = std::tan(delta_rad);
  out.vy_mps = s.vx_mps * vehicle_.lr_m * t / vehicle_.wheelbase_m();
  out.r_rad_s = s.vx_mps * t / vehicle_.wheelbase_m();
  return out;
}

VehicleState SingleTrack::step(const VehicleState& s, double dt_s, double delta0_rad, double delta1_rad,
                               double vx1_mps) const noexcept {
  const double ax = (vx1_mps - s.vx_mps) / dt_s;
  const double delta_mid = 0.5 * (delta0_rad + delta1_rad);
  VehicleState out;
  if (s.vx_mps < options_.low_speed_mps) {
    // Kinematic mode: the lateral states are algebraic; integrate the pose only.
    auto f = [&](const VehicleState& x, double delta) {
      VehicleState k = kinematic_lateral(x, delta);
      VehicleState d{};
      const double c = std::cos(x.psi_rad);
      const double sn = std::sin(x.psi_rad);
      d.x_m = k.vx_mps * c - k.vy_mps * sn;
      d.y_m = k.vx_mps * sn + k.vy_mps * c;
      d.psi_rad = k.r_rad_s;
      d.vx_mps = ax;
      return d;
    };
    const VehicleState k1 = f(s, delta0_rad);
    const VehicleState k2 = f(add_scaled(s, k1, 0.5 * dt_s), delta_mid);
    const VehicleState k3 = f(add_scaled(s, k2, 0.5 * dt_s), delta_mid);
    const VehicleState k4 = f(add_scaled(s, k3, dt_s), delta1_rad);
    out = s;
    out.x_m += dt_s / 6.0 * (k1.x_m + 2.0 * k2.x_m + 2.0 * k3.x_m + k4.x_m);
    out.y_m += dt_s / 6.0 * (k1.y_m + 2.0 * k2.y_m + 2.0 * k3.y_m + k4.y_m);
    out.psi_rad += dt_s / 6.0 * (k1.psi_rad + 2.0 * k2.psi_rad + 2.0 * k3.psi_rad + k4.psi_rad);
    out.vx_mps = vx1_mps;
    return kinematic_lateral(out, delta1_rad);
  }
  const VehicleState k1 = derivative(s, delta0_rad, ax);
  const VehicleState k2 = derivative(add_scaled(s, k1, 0.5 * dt_s), delta_mid, ax);
  const VehicleState k3 = derivative(add_scaled(s, k2, 0.5 * dt_s), delta_mid, ax);
  const VehicleState k4 = derivative(add_scaled(s, k3, dt_s), delta1_rad, ax);
  out = s;
  out.x_m += dt_s / 6.0 * (k1.x_m + 2.0 * k2.x_m + 2.0 * k3.x_m + k4.x_m);
  out.y_m += dt_s / 6.0 * (k1.y_m + 2.0 * k2.y_m + 2.0 * k3.y_m + k4.y_m);
  out.psi_rad += dt_s / 6.0 * (k1.psi_rad + 2.0 * k2.psi_rad + 2.0 * k3.psi_rad + k4.psi_rad);
  out.vy_mps += dt_s / 6.0 * (k1.vy_mps + 2.0 * k2.vy_mps + 2.0 * k3.vy_mps + k4.vy_mps);
  out.r_rad_s += dt_s / 6.0 * (k1.r_rad_s + 2.0 * k2.r_rad_s + 2.0 * k3.r_rad_s + k4.r_rad_s);
  out.vx_mps = vx1_mps;  // prescribed: no drift from the integration
  return out;
}

}  // namespace latctl::plant
