// Vehicle parameters of the single-track model, in SI units (the config's degrees are converted on load). The
// fields are declared once, with their [vehicle] keys, units and ranges, in latctl/params/vehicle.def.
#pragma once

#include <iterator>

#include "latctl/params/vehicle.hpp"

namespace latctl::core {

struct VehicleParams {
  // mass_kg, yaw_inertia_kgm2, lf_m and lr_m (centre of gravity to the front / rear axle), cf_axle_n_per_rad and
  // cr_axle_n_per_rad (cornering stiffness of a whole AXLE, both tyres, i.e. 2*C_alpha of one tyre: docs/theory.md,
  // section 2), steering_ratio (steering-wheel angle / front-wheel angle), max_swa_rad and max_swa_rate_rad_s (the
  // actuator's limits on the steering-wheel angle and rate). Zero until set: every key is required.
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  type field = ::latctl::params::struct_default<type>(def, to_si);
#include "latctl/params/vehicle.def"
#undef LATCTL_PARAM

  [[nodiscard]] constexpr double wheelbase_m() const noexcept { return lf_m + lr_m; }

  // Understeer gradient Kv [rad/(m/s^2)] (docs/theory.md, section 5): delta_ss = kappa * (L + Kv * v^2).
  [[nodiscard]] constexpr double understeer_gradient() const noexcept {
    const double l = wheelbase_m();
    return lr_m * mass_kg / (cf_axle_n_per_rad * l) - lf_m * mass_kg / (cr_axle_n_per_rad * l);
  }
};

// Field access for every declared [vehicle] key, in the order of params::kVehicle.
inline constexpr params::Access<VehicleParams> kVehicleParamAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)   \
  {[](const VehicleParams& p) { return static_cast<double>(p.field); }, \
   [](VehicleParams& p, double v) { p.field = ::latctl::params::from_si<type>(v); }},
#include "latctl/params/vehicle.def"
#undef LATCTL_PARAM
};
static_assert(std::size(kVehicleParamAccess) == std::size(params::kVehicle));

}  // namespace latctl::core
