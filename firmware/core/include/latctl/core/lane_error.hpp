// Target point and 4-state error (docs/theory.md, sections 6 and 7) from the lane-centre polynomial in the vehicle
// frame, where the vehicle sits at the origin with heading 0.
#pragma once

#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {

struct LaneError {
  Vec4 e = Vec4::Zero();         // [e_d m, e_d_dot m/s, e_phi rad, e_phi_dot rad/s], vehicle relative to the centre
  double curvature_per_m = 0.0;  // centre-line curvature at the reference point (robust formula)
  double ref_x_m = 0.0;          // reference (preview) point Dx, Dy
  double ref_y_m = 0.0;
  double ref_heading_rad = 0.0;  // centre-line heading at the reference point, relative to the vehicle
};

// Reference point at Dx = vx * preview_time_s on the centre line, with its heading and curvature. The error is taken
// against the osculating circle of the centre line at that point: e_d is the signed distance of the vehicle from
// that circle and e_phi is measured against the circle's heading at the vehicle's projection (theta_r' = theta_r +
// kappa e_s, here in closed form), so that the preview point moves curvature and heading information forward
// without biasing e_d or e_phi on a curve. On a straight road this is exactly the error of docs/theory.md, section 6.
// vy: lateral body velocity (see steady_state_lateral_velocity_mps). False when the geometry is degenerate (vehicle
// near or beyond the centre of curvature) or non-finite.
[[nodiscard]] bool compute_lane_error(const LanePolynomial& centre, double vx_mps, double vy_mps, double yaw_rate_rad_s,
                                      double preview_time_s, LaneError& out) noexcept;

}  // namespace latctl::core
