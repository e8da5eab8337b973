// Lane polynomial geometry, including the design decisions of docs/theory.md, section 7: no curvature as 1/(2 c2)
// (divides by zero on a straight road, NaN for c2 of opposite signs), and 1.5, not 3, on the mean c3.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/core/lane_polynomial.hpp"

namespace latctl::core {
namespace {

// Signed curvature of the circle through three points (Menger curvature): an independent reference for the
// analytic formula, converging as O(h^2).
double menger_curvature(const LanePolynomial& p, double x, double h) {
  const double ax = x - h, ay = p.y(x - h);
  const double bx = x, by = p.y(x);
  const double cx = x + h, cy = p.y(x + h);
  const double cross = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  const double ab = std::hypot(bx - ax, by - ay);
  const double bc = std::hypot(cx - bx, cy - by);
  const double ca = std::hypot(ax - cx, ay - cy);
  return 2.0 * cross / (ab * bc * ca);
}

double arc_length(const LanePolynomial& p, double x0, double x1) {
  // Simpson, fine enough for a curvature-rate check.
  const int n = 2000;
  const double h = (x1 - x0) / n;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double x = x0 + i * h;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    s += w * std::sqrt(1.0 + p.dy(x) * p.dy(x));
  }
  return s * h / 3.0;
}

TEST(LanePolynomial, EvaluatesCubicAndDerivatives) {
  const LanePolynomial p{0.5, 0.02, 1e-3, 2e-5};
  // By hand at x = 10: 0.5 + 0.2 + 0.1 + 0.02.
  EXPECT_NEAR(p.y(10.0), 0.82, 1e-15);
  EXPECT_NEAR(p.dy(10.0), 0.02 + 0.02 + 0.006, 1e-15);
  EXPECT_NEAR(p.d2y(10.0), 0.002 + 0.0012, 1e-15);
  EXPECT_NEAR(p.d3y(), 1.2e-4, 1e-18);
}

TEST(LanePolynomial, StraightRoadHasZeroCurvatureEverywhere) {
  const LanePolynomial straight{1.7, 0.05, 0.0, 0.0};
  for (double x : {0.0, 2.0, 30.0, 100.0}) {
    EXPECT_EQ(straight.curvature(x), 0.0) << x;
    EXPECT_EQ(straight.curvature_rate(x), 0.0) << x;
  }
}

TEST(LanePolynomial, CurvatureAtVertexIsTwiceC2) {
  EXPECT_DOUBLE_EQ((LanePolynomial{0.0, 0.0, 0.001, 0.0}.curvature(0.0)), 0.002);
  EXPECT_DOUBLE_EQ((LanePolynomial{0.0, 0.0, -0.001, 0.0}.curvature(0.0)), -0.002);
}

TEST(LanePolynomial, CurvatureMatchesThreePointCircleOnSlopedCubic) {
  const LanePolynomial p{0.3, 0.15, 2e-3, -4e-5};
  for (double x : {0.0, 1.0, 5.0, 20.0}) {
    EXPECT_NEAR(p.curvature(x), menger_curvature(p, x, 1e-3), 1e-9) << x;
  }
}

TEST(LanePolynomial, CurvatureRateMatchesDifferenceAlongArc) {
  const LanePolynomial p{0.0, 0.1, 1e-3, 5e-5};
  const double x = 10.0, h = 0.01;
  const double ds = arc_length(p, x - h, x + h);
  const double numeric = (p.curvature(x + h) - p.curvature(x - h)) / ds;
  EXPECT_NEAR(p.curvature_rate(x), numeric, 1e-9);
}

TEST(LanePolynomial, CentreOfOppositeC2IsFiniteAndStraight) {
  // A curvature 1/Rm with Rm = mean(1/(2 c2_left), 1/(2 c2_right)) would be 1/0 here.
  const LanePolynomial left{1.8, 0.0, 0.002, 0.0};
  const LanePolynomial right{-1.8, 0.0, -0.002, 0.0};
  const LanePolynomial c = mean(left, right);
  EXPECT_EQ(c.curvature(0.0), 0.0);
  EXPECT_EQ(c.curvature(3.0), 0.0);
  // Nearly opposite, tiny: finite and equal to the centre polynomial's own curvature 2 * mean(c2).
  const LanePolynomial c2 = mean(LanePolynomial{1.8, 0.0, 1e-9, 0.0}, LanePolynomial{-1.8, 0.0, -0.5e-9, 0.0});
  EXPECT_TRUE(std::isfinite(c2.curvature(0.0)));
  EXPECT_NEAR(c2.curvature(0.0), 0.5e-9, 1e-24);
}

TEST(LanePolynomial, MeanC3EntersTheHeadingWithFactorOnePointFive) {
  // Left c3 = 2e-4, right c3 = 0: the centre's derivative at x carries 3 * mean(c3) x^2 = 1.5 (c3l + c3r) x^2.
  const LanePolynomial c = mean(LanePolynomial{1.8, 0.0, 0.0, 2e-4}, LanePolynomial{-1.8, 0.0, 0.0, 0.0});
  const double x = 10.0;
  EXPECT_NEAR(c.heading(x), std::atan(1.5 * 2e-4 * 100.0), 1e-15);           // atan(0.03)
  EXPECT_GT(std::fabs(c.heading(x) - std::atan(3.0 * 2e-4 * 100.0)), 0.02);  // not a factor 3
}

TEST(LanePolynomial, FiniteDetectsEveryCoefficient) {
  EXPECT_TRUE((LanePolynomial{1, 2, 3, 4}.finite()));
  EXPECT_FALSE((LanePolynomial{NAN, 0, 0, 0}.finite()));
  EXPECT_FALSE((LanePolynomial{0, INFINITY, 0, 0}.finite()));
  EXPECT_FALSE((LanePolynomial{0, 0, NAN, 0}.finite()));
  EXPECT_FALSE((LanePolynomial{0, 0, 0, -INFINITY}.finite()));
}

}  // namespace
}  // namespace latctl::core
