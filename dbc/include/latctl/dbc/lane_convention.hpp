// The one place where the camera's lane-line sign convention meets ISO 8855.
//
// Mobileye's LKA frames (0x766..0x769) describe each line as y = C0 + C1*x + C2*x^2 + C3*x^3 with x forward and
// y positive to the RIGHT of the vehicle: a left line has C0 < 0, a line curving right has C2 > 0. Evidence: Apollo's
// third_party_perception Mobileye conversion negates C0, C1, C2 and C3 (and obstacle y) with the comment
// "Convert everything to FLU" (front-left-up, i.e. ISO 8855), ApolloAuto/apollo PR #3020 "update lane marker
// direction". The controller works in ISO 8855 (x forward, y LEFT, yaw CCW positive), so the mirror y -> -y
// negates all four coefficients. The frames carry C1 as a "heading angle" in rad; the controller uses it as the
// polynomial slope dy/dx at x = 0 (they agree to first order, as in the camera's own model).
#pragma once

namespace latctl::dbc {

struct LaneCoefficients {
  double c0_m = 0.0;       // lateral offset at x = 0
  double c1 = 0.0;         // slope dy/dx at x = 0 (rad for small angles)
  double c2_per_m = 0.0;   // half the curvature at x = 0
  double c3_per_m2 = 0.0;  // a sixth of the curvature rate
};

// Mobileye (y right) -> ISO 8855 (y left).
[[nodiscard]] constexpr LaneCoefficients mobileye_lane_to_iso8855(const LaneCoefficients& mobileye) noexcept {
  return {-mobileye.c0_m, -mobileye.c1, -mobileye.c2_per_m, -mobileye.c3_per_m2};
}

// The mirror is its own inverse; encoders of simulated camera frames use this name so the reader sees the
// direction, while the convention itself stays in the function above.
[[nodiscard]] constexpr LaneCoefficients iso8855_lane_to_mobileye(const LaneCoefficients& iso) noexcept {
  return mobileye_lane_to_iso8855(iso);
}

}  // namespace latctl::dbc
