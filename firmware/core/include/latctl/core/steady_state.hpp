// Steady-state cornering of the linear single-track model (docs/theory.md, sections 2 and 5): the steer angle a curve
// needs, and the sideslip the car shows while cornering. Per-AXLE cornering stiffness throughout (VehicleParams).
#pragma once

#include "latctl/core/vehicle.hpp"

namespace latctl::core {

// delta_ss = kappa (L + Kv v^2): front-wheel angle that holds curvature kappa at speed v.
[[nodiscard]] double steady_state_front_angle_rad(const VehicleParams& p, double curvature_per_m,
                                                  double speed_mps) noexcept;

// lr - lf m v^2 / (C_r L): the factor that turns curvature into sideslip (beta_ss = factor * kappa), and the yaw
// rate into the steady lateral velocity (Vy = factor * r).
[[nodiscard]] double steady_state_sideslip_factor_m(const VehicleParams& p, double speed_mps) noexcept;

// beta_ss = lr kappa - lf m v^2 kappa / (C_r L), the body sideslip angle (velocity direction minus heading) while
// cornering steadily; the steady-state heading error e2 of the error model is -beta_ss.
[[nodiscard]] double steady_state_sideslip_rad(const VehicleParams& p, double curvature_per_m,
                                               double speed_mps) noexcept;

// Lateral body velocity Vy = v beta_ss(kappa, v) while following curvature kappa at speed v: the controller's
// estimate of Vy (it has no Vy sensor), exact in steady cornering. It is taken from the REFERENCE curvature, not
// from the measured yaw rate: r-based, Vy = (lr - lf m v^2 / (C_r L)) r would feed the yaw rate back through k2,
// and above ~15 m/s (MKZ) that factor is negative enough to cancel the LQR's yaw damping (k4 + k2 * factor < 0).
[[nodiscard]] double steady_state_lateral_velocity_mps(const VehicleParams& p, double curvature_per_m,
                                                       double speed_mps) noexcept;

}  // namespace latctl::core
