// Target point and 4-state error (docs/theory.md, sections 6-7). Sign convention: e_d > 0 when the vehicle is LEFT of
// the centre line, e_phi > 0 when the vehicle heads counter-clockwise of it.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/core/lane_error.hpp"

namespace latctl::core {
namespace {

TEST(LaneError, VehicleLeftOfAStraightCentreHasPositiveOffset) {
  // Centre line 0.5 m to the right of the vehicle, parallel.
  LaneError e;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{-0.5, 0.0, 0.0, 0.0}, 20.0, 0.0, 0.0, 0.1, e));
  EXPECT_NEAR(e.e(0), 0.5, 1e-15);
  EXPECT_NEAR(e.e(1), 0.0, 1e-15);
  EXPECT_NEAR(e.e(2), 0.0, 1e-15);
  EXPECT_NEAR(e.e(3), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(e.ref_x_m, 2.0);  // Dx = 20 m/s * 0.1 s
  EXPECT_DOUBLE_EQ(e.ref_y_m, -0.5);
}

TEST(LaneError, VehicleRightOfCentreHasNegativeOffset) {
  LaneError e;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{0.5, 0.0, 0.0, 0.0}, 20.0, 0.0, 0.0, 0.1, e));
  EXPECT_NEAR(e.e(0), -0.5, 1e-15);
}

TEST(LaneError, CentreHeadingLeftMeansNegativeHeadingError) {
  // Vehicle on the line, the line turned 0.1 rad counter-clockwise of the vehicle: e_phi = psi - psi_des = -0.1.
  LaneError e;
  const double vx = 20.0, vy = 0.3;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{0.0, std::tan(0.1), 0.0, 0.0}, vx, vy, 0.0, 0.1, e));
  EXPECT_NEAR(e.e(0), 0.0, 1e-15);
  EXPECT_NEAR(e.e(2), -0.1, 1e-15);
  EXPECT_NEAR(e.e(1), vx * std::sin(-0.1) + vy * std::cos(-0.1), 1e-14);  // docs/theory.md 6: Vx sin + Vy cos
  EXPECT_NEAR(e.ref_heading_rad, 0.1, 1e-15);
}

TEST(LaneError, OffsetAndHeadingOnAStraightRoadAreExactForAnyPreview) {
  // Vehicle e1 left of a straight centre, heading e2 counter-clockwise of it. In the vehicle frame the line is
  // y = -e1 / cos(e2) - tan(e2) x.
  for (double e1 : {-0.7, 0.4}) {
    for (double e2 : {-0.05, 0.08}) {
      for (double preview : {0.0, 0.1, 0.3}) {
        LaneError e;
        ASSERT_TRUE(compute_lane_error(LanePolynomial{-e1 / std::cos(e2), -std::tan(e2), 0.0, 0.0}, 25.0, 0.0, 0.0,
                                       preview, e));
        EXPECT_NEAR(e.e(0), e1, 1e-14);
        EXPECT_NEAR(e.e(2), e2, 1e-14);
        EXPECT_NEAR(e.e(1), 25.0 * std::sin(e2), 1e-13);
      }
    }
  }
}

TEST(LaneError, PreviewOnACurveDoesNotBiasOffsetOrHeading) {
  // Vehicle on y = kappa x^2 / 2 with its tangent. Measured naively at the preview point Dx = 2.5 m, n'd would be
  // kappa Dx^2 / 2 = 12.5 mm and the heading error -atan(kappa Dx) = -10 mrad. Against the osculating circle both
  // vanish up to the parabola's departure from a circle, O(kappa^3 Dx^4) ~ 2.5e-6.
  const double kappa = 1.0 / 250.0;
  LaneError e;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{0.0, 0.0, 0.5 * kappa, 0.0}, 25.0, 0.0, 0.0, 0.1, e));
  EXPECT_LT(std::fabs(e.e(0)), 1e-5);
  EXPECT_LT(std::fabs(e.e(2)), 1e-5);
  EXPECT_NEAR(e.ref_y_m, 0.0125, 1e-15);
  EXPECT_NEAR(e.curvature_per_m, kappa / std::pow(1.0 + kappa * kappa * 6.25, 1.5), 1e-15);
}

TEST(LaneError, HeadingRateIsYawRateMinusCurvatureTimesPathSpeed) {
  // Preview 0 on y = kappa x^2/2: kappa_r = kappa, e_d = 0, e_phi = 0, s_dot = vx; e_phi_dot = r - kappa vx.
  const double kappa = 0.004, vx = 20.0;
  LaneError e;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{0.0, 0.0, 0.5 * kappa, 0.0}, vx, 0.0, 0.1, 0.0, e));
  EXPECT_NEAR(e.e(3), 0.1 - kappa * vx, 1e-15);
  ASSERT_TRUE(compute_lane_error(LanePolynomial{0.0, 0.0, 0.5 * kappa, 0.0}, vx, 0.0, kappa * vx, 0.0, e));
  EXPECT_NEAR(e.e(3), 0.0, 1e-15);
}

TEST(LaneError, OffsetOnACurveScalesThePathSpeed) {
  // Vehicle 1 m left (inside) of a left curve, preview 0: s_dot = vx / (1 - kappa e_d).
  const double kappa = 0.01, vx = 10.0;
  LaneError e;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{-1.0, 0.0, 0.5 * kappa, 0.0}, vx, 0.0, 0.0, 0.0, e));
  EXPECT_NEAR(e.e(0), 1.0, 1e-15);
  EXPECT_NEAR(e.e(3), -kappa * vx / (1.0 - kappa * 1.0), 1e-14);
}

TEST(LaneError, StraightRoadIsNotADivisionByZero) {
  LaneError e;
  ASSERT_TRUE(compute_lane_error(LanePolynomial{0.3, 0.01, 0.0, 0.0}, 30.0, 0.1, 0.01, 0.1, e));
  EXPECT_TRUE(e.e.allFinite());
  EXPECT_EQ(e.curvature_per_m, 0.0);
}

TEST(LaneError, RefusesVehicleNearTheCentreOfCurvatureAndNonFiniteInput) {
  // R = 5 m left curve whose line is 5.1 m to the right: the vehicle sits 0.1 m from the centre of curvature.
  LaneError e;
  EXPECT_FALSE(compute_lane_error(LanePolynomial{-5.1, 0.0, 0.1, 0.0}, 10.0, 0.0, 0.0, 0.0, e));
  EXPECT_FALSE(compute_lane_error(LanePolynomial{NAN, 0.0, 0.0, 0.0}, 10.0, 0.0, 0.0, 0.1, e));
  EXPECT_FALSE(compute_lane_error(LanePolynomial{}, 10.0, NAN, 0.0, 0.1, e));
}

}  // namespace
}  // namespace latctl::core
