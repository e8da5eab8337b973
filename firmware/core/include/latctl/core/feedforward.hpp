// Curvature feedforward (docs/theory.md, section 5; Rajamani eq. 3.12) for u = -K e + delta_ff, with the per-AXLE
// stiffness of VehicleParams everywhere (Apollo mixes per-axle and per-tyre values in this formula; we do not).
#pragma once

#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

// delta_ff = kappa (L + Kv v^2) - k3 (lr kappa - lf m v^2 kappa / (C_r L)): the steady-state steer angle minus the
// feedback the steady-state heading error (-beta_ss) would produce, so that the steady-state e1 is zero.
// k3 = K(2), the gain on e_phi. Front-wheel angle in rad.
[[nodiscard]] double feedforward_front_angle_rad(const VehicleParams& p, const Gain& k, double speed_mps,
                                                 double curvature_per_m) noexcept;

}  // namespace latctl::core
