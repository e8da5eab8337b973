// The return path: the reference offset that glides back to the lane centre within its own limits.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "latctl/core/return_path.hpp"

namespace latctl::core {
namespace {

constexpr double kDt = 0.01;

TEST(ReturnPath, FromRestGoesBackToTheCentreWithoutOvershootWithinItsLimits) {
  for (double r0 : {0.5, -0.5, 2.0, 3.6}) {
    ReturnPath path;
    path.configure(ReturnPathLimits{0.5, 1.0, 1.5});
    path.start(r0, 0.0, 0.0);
    double prev_a = 0.0;
    for (int i = 0; i < 2000; ++i) {
      path.step(kDt);
      ASSERT_GE(path.offset_m() * (r0 > 0 ? 1.0 : -1.0), -1e-4) << "crossed the centre, r0 = " << r0;
      ASSERT_LE(std::fabs(path.rate_mps()), 0.5 * 1.01)
          << "speed (soft: the lagging inner loops overshoot it by ~0.1 %)";
      ASSERT_LE(std::fabs(path.accel_mps2()), 1.0 + 1e-9);
      ASSERT_LE(std::fabs(path.accel_mps2() - prev_a), 1.5 * kDt + 1e-12) << "jerk";
      prev_a = path.accel_mps2();
    }
    EXPECT_LT(std::fabs(path.offset_m()), 1e-6) << r0;
  }
}

TEST(ReturnPath, InitialLateralSpeedIsBroughtDownAtTheAccelerationLimit) {
  ReturnPath path;
  path.configure(ReturnPathLimits{0.5, 1.0, 1.5});
  path.start(0.0, 1.0, 0.0);  // moving away at 1 m/s (a heading error of 0.05 rad at 20 m/s)
  double peak = 0.0;
  for (int i = 0; i < 2000; ++i) {
    path.step(kDt);
    peak = std::max(peak, path.offset_m());
    ASSERT_LE(std::fabs(path.accel_mps2()), 1.0 + 1e-9);
  }
  // Stopping 1 m/s at <= 1 m/s^2 (reached with jerk 1.5) takes at least 0.5 m.
  EXPECT_GT(peak, 0.5);
  EXPECT_LT(std::fabs(path.offset_m()), 1e-6);
}

TEST(ReturnPath, SmallOffsetsFollowTheLinearZeroOrderHoldSystem) {
  // r0 = 1 cm: no saturation is reached (k1 r = 0.01 m/s, k2 k1 r = 0.03 m/s^2, k3 k2 k1 r = 0.3 m/s^3), so the path
  // is the discrete system x+ = Phi x + Gamma j, j = -[k3 k2 k1, k3 k2, k3] x, with Phi, Gamma of a triple integrator
  // under constant jerk over dt.
  const double k1 = ReturnPath::kPositionGain, k2 = ReturnPath::kSpeedGain, k3 = ReturnPath::kAccelGain;
  Eigen::Matrix3d phi;
  phi << 1, kDt, kDt * kDt / 2, 0, 1, kDt, 0, 0, 1;
  const Eigen::Vector3d gamma(kDt * kDt * kDt / 6, kDt * kDt / 2, kDt);
  const Eigen::RowVector3d gain(k3 * k2 * k1, k3 * k2, k3);
  Eigen::Vector3d x(0.01, 0.0, 0.0);
  ReturnPath path;
  path.configure(ReturnPathLimits{0.5, 1.0, 1.5});
  path.start(0.01, 0.0, 0.0);
  for (int i = 0; i < 300; ++i) {
    x = phi * x - gamma * (gain * x);
    path.step(kDt);
    ASSERT_NEAR(path.offset_m(), x(0), 1e-15);
    ASSERT_NEAR(path.rate_mps(), x(1), 1e-15);
    ASSERT_NEAR(path.accel_mps2(), x(2), 1e-14);
  }
}

TEST(ReturnPath, NoTimeNoMotionAndGarbageStartsAtZero) {
  ReturnPath path;
  path.configure(ReturnPathLimits{0.5, 1.0, 1.5});
  path.start(0.3, 0.1, 0.2);
  path.step(0.0);
  path.step(-1.0);
  path.step(NAN);
  EXPECT_EQ(path.offset_m(), 0.3);
  EXPECT_EQ(path.rate_mps(), 0.1);
  EXPECT_EQ(path.accel_mps2(), 0.2);
  path.start(NAN, INFINITY, -INFINITY);
  EXPECT_EQ(path.offset_m(), 0.0);
  EXPECT_EQ(path.rate_mps(), 0.0);
  EXPECT_EQ(path.accel_mps2(), 0.0);
}

}  // namespace
}  // namespace latctl::core
