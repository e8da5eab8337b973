// ISO 11270 limits through the steady-state single-track model.
#include "latctl/core/steering_limits.hpp"

#include <algorithm>
#include <cmath>

namespace latctl::core {

SteeringLimits steering_limits(const VehicleParams& p, const ControllerParams& c, double speed_mps) noexcept {
  SteeringLimits lim{p.max_swa_rad, p.max_swa_rate_rad_s};
  if (!(speed_mps >= 0.1) || !std::isfinite(speed_mps)) return lim;
  const double v2 = speed_mps * speed_mps;
  // Steering-wheel angle per unit curvature at this speed; kept >= 0 so that a non-finite result cannot arise.
  const double swa_per_curvature = std::max(0.0, p.steering_ratio * (p.wheelbase_m() + p.understeer_gradient() * v2));
  lim.angle_rad = std::min(lim.angle_rad, swa_per_curvature * c.max_lateral_accel_mps2 / v2);
  lim.rate_rad_s = std::min(lim.rate_rad_s, swa_per_curvature * c.max_lateral_jerk_mps3 / v2);
  // The steady-state bound alone lets low speeds steer fast: there v^2 / (L + Kv v^2) is small, but the front
  // axle's force follows the wheel at once, so a_y jumps by Cf / m per radian before any yaw builds up (the direct
  // term of the single-track model). Below about sqrt(L Cf / m) (15 m/s for the MKZ) that term sets the jerk.
  lim.rate_rad_s =
      std::min(lim.rate_rad_s, p.steering_ratio * p.mass_kg * c.max_lateral_jerk_mps3 / p.cf_axle_n_per_rad);
  return lim;
}

}  // namespace latctl::core
