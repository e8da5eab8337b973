// Lane error against the osculating circle at the preview point.
#include "latctl/core/lane_error.hpp"

#include <cmath>

#include "latctl/core/angle.hpp"

namespace latctl::core {
namespace {

// 1 - kappa e_d below this: the vehicle is within 10 % of the radius from the centre of curvature; the error model
// means nothing there.
constexpr double kMinDistanceFactor = 0.1;

}  // namespace

bool compute_lane_error(const LanePolynomial& centre, double vx_mps, double vy_mps, double yaw_rate_rad_s,
                        double preview_time_s, LaneError& out) noexcept {
  const double dx = vx_mps * preview_time_s;
  const double dy = centre.y(dx);
  const double theta = centre.heading(dx);
  const double kappa = centre.curvature(dx);
  const double ct = std::cos(theta);
  const double st = std::sin(theta);

  // d = vehicle - reference = (-dx, -dy); a = n'd (normal, left of the centre line), b = tau'd (along it).
  const double a = dx * st - dy * ct;
  const double b = -dx * ct - dy * st;
  // Signed distance to the circle through the reference point with curvature kappa, in the form that has no 0/0
  // at kappa = 0: (1/kappa)(1 - sqrt((1 - kappa a)^2 + (kappa b)^2)).
  const double q = 1.0 - kappa * a;
  const double e_d = (2.0 * a - kappa * (a * a + b * b)) / (1.0 + std::sqrt(q * q + kappa * kappa * b * b));
  const double one_minus_ke = 1.0 - kappa * e_d;
  if (!(one_minus_ke >= kMinDistanceFactor)) return false;
  // Heading of the circle at the vehicle's projection: theta + (turned angle along the arc).
  const double theta_proj = theta + std::atan2(kappa * b, q);
  const double e_phi = wrap_angle(-theta_proj);
  const double ce = std::cos(e_phi);
  const double se = std::sin(e_phi);
  const double s_dot = (vx_mps * ce - vy_mps * se) / one_minus_ke;

  LaneError r;
  r.e(0) = e_d;
  r.e(1) = vx_mps * se + vy_mps * ce;
  r.e(2) = e_phi;
  r.e(3) = yaw_rate_rad_s - kappa * s_dot;
  r.curvature_per_m = kappa;
  r.ref_x_m = dx;
  r.ref_y_m = dy;
  r.ref_heading_rad = theta;
  if (!r.e.allFinite() || !std::isfinite(kappa)) return false;
  out = r;
  return true;
}

}  // namespace latctl::core
