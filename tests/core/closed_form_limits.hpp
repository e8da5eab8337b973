// The property test's own closed form of the steering limits (kept apart from core::steering_limits on purpose, so
// that the property test does not check the limiter against itself): at speed v, in degrees of steering wheel,
//   angle = min(actuator, ratio (L + Kv v^2) a_max / v^2),
//   rate  = min(actuator, ratio (L + Kv v^2) j_max / v^2, ratio m j_max / Cf)   (the front axle's direct jerk),
// the actuator limits alone below 0.1 m/s. Tested against the golden table (steering_limits_golden_test.cpp).
#pragma once

#include <algorithm>

#include "latctl/core/controller_params.hpp"
#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core::testing {

struct ClosedFormLimits {
  double angle_deg;
  double rate_deg_s;
};

inline ClosedFormLimits closed_form_limits(const VehicleParams& p, const ControllerParams& c, double v) {
  const double act_a = p.max_swa_rad * kDegPerRad, act_r = p.max_swa_rate_rad_s * kDegPerRad;
  if (!(v >= 0.1)) return {act_a, act_r};
  const double l = p.lf_m + p.lr_m;
  const double kv = p.mass_kg / l * (p.lr_m / p.cf_axle_n_per_rad - p.lf_m / p.cr_axle_n_per_rad);
  const double per_curvature = p.steering_ratio * (l + kv * v * v) * kDegPerRad;
  return {std::min(act_a, per_curvature * c.max_lateral_accel_mps2 / (v * v)),
          std::min({act_r, per_curvature * c.max_lateral_jerk_mps3 / (v * v),
                    p.steering_ratio * p.mass_kg * c.max_lateral_jerk_mps3 / p.cf_axle_n_per_rad * kDegPerRad})};
}

}  // namespace latctl::core::testing
