// Steady-state single-track relations.
#include "latctl/core/steady_state.hpp"

namespace latctl::core {
double steady_state_sideslip_factor_m(const VehicleParams& p, double v) noexcept {
  return p.lr_m - p.lf_m * p.mass_kg * v * v / (p.cr_axle_n_per_rad * p.wheelbase_m());
}

double steady_state_front_angle_rad(const VehicleParams& p, double curvature_per_m, double speed_mps) noexcept {
  return curvature_per_m * (p.wheelbase_m() + p.understeer_gradient() * speed_mps * speed_mps);
}

double steady_state_sideslip_rad(const VehicleParams& p, double curvature_per_m, double speed_mps) noexcept {
  return steady_state_sideslip_factor_m(p, speed_mps) * curvature_per_m;
}

double steady_state_lateral_velocity_mps(const VehicleParams& p, double curvature_per_m, double speed_mps) noexcept {
  return speed_mps * steady_state_sideslip_rad(p, curvature_per_m, speed_mps);
}

}  // namespace latctl::core
