// Steady-state relations and the curvature feedforward. Numbers for the Rajamani sedan are worked by hand in the
// comments; the last tests check the feedforward against the equilibrium of the linear error model itself.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "latctl/core/feedforward.hpp"
#include "latctl/core/model.hpp"
#include "latctl/core/steady_state.hpp"

namespace latctl::core {
namespace {

VehicleParams rajamani() {
  VehicleParams p;
  p.mass_kg = 1573.0;
  p.yaw_inertia_kgm2 = 2873.0;
  p.lf_m = 1.1;
  p.lr_m = 1.58;
  p.cf_axle_n_per_rad = 160000.0;
  p.cr_axle_n_per_rad = 160000.0;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 500.0 * kRadPerDeg;
  p.max_swa_rate_rad_s = 400.0 * kRadPerDeg;
  return p;
}

// L = 2.68; Kv = (1.58 - 1.1) * 1573 / (160000 * 2.68) = 755.04 / 428800 = 1.7608209e-3 rad/(m/s^2).
// v = 20, kappa = 0.002: delta_ss = 0.002 (2.68 + 400 Kv) = 6.7686567e-3 rad;
// beta_ss = 1.58 * 0.002 - 1.1 * 1573 * 400 * 0.002 / 428800 = 3.16e-3 - 3.2281716e-3 = -6.81716e-5 rad.
TEST(SteadyState, SteerAngleAndSideslipOfTheRajamaniSedan) {
  const VehicleParams p = rajamani();
  EXPECT_NEAR(steady_state_front_angle_rad(p, 0.002, 20.0), 6.7686567164179e-3, 1e-15);
  EXPECT_NEAR(steady_state_sideslip_rad(p, 0.002, 20.0), -6.81716417910e-5, 1e-15);
  // Vy = v beta_ss while following kappa = 0.002 at 20 m/s.
  EXPECT_NEAR(steady_state_lateral_velocity_mps(p, 0.002, 20.0), 20.0 * -6.81716417910e-5, 1e-15);
  // Low speed: sideslip -> lr kappa (rear axle rolls without slip).
  EXPECT_NEAR(steady_state_sideslip_rad(p, 0.01, 0.0), 0.0158, 1e-15);
  EXPECT_EQ(steady_state_lateral_velocity_mps(p, 0.01, 0.0), 0.0);
  EXPECT_EQ(steady_state_lateral_velocity_mps(p, 0.0, 30.0), 0.0) << "straight road: no sideslip";
}

TEST(Feedforward, MatchesTheHandCalculation) {
  // delta_ff = delta_ss - k3 beta_ss = 6.7686567e-3 + 0.8 * 6.81716e-5 = 6.8231940e-3 rad.
  const Gain k(0.3, 0.05, 0.8, 0.07);
  EXPECT_NEAR(feedforward_front_angle_rad(rajamani(), k, 20.0, 0.002), 6.823194029850746e-3, 1e-15);
  EXPECT_EQ(feedforward_front_angle_rad(rajamani(), k, 20.0, 0.0), 0.0);
  // Odd in curvature: a right curve needs the mirrored angle.
  EXPECT_NEAR(feedforward_front_angle_rad(rajamani(), k, 20.0, -0.002), -6.823194029850746e-3, 1e-15);
}

TEST(Feedforward, UsesPerAxleStiffnessNotApollosMix) {
  // Apollo builds A with its per-axle cf/cr but divides them by 2 again in Kv and in the last term of the
  // feedforward (as if they were per tyre), halving both: 5.36e-3 + 0.5 Kv 400 0.002 - 0.8 (3.16e-3 - 0.5 *
  // 3.2281716e-3) = 4.8275970e-3 rad, 2 mrad (30 %) short of the value that zeroes the offset.
  const Gain k(0.3, 0.05, 0.8, 0.07);
  const double ours = feedforward_front_angle_rad(rajamani(), k, 20.0, 0.002);
  EXPECT_GT(std::fabs(ours - 4.827597014925373e-3), 1.9e-3);
}

// Equilibrium of d/dt e = A e + B1 (-K e + delta_ff) + B2 v kappa: (A - B1 K) e = -(B1 delta_ff + B2 v kappa).
Vec4 equilibrium(const VehicleParams& p, const Gain& k, double v, double kappa, double delta_ff) {
  const ErrorModel m = error_model(p, v);
  const Mat4 acl = m.a - m.b1 * k;
  const Vec4 rhs = -(m.b1 * delta_ff + m.b2 * v * kappa);
  return acl.fullPivLu().solve(rhs);
}

TEST(Feedforward, ZeroesTheSteadyStateOffsetOfTheLinearModel) {
  const VehicleParams p = rajamani();
  const Gain k(0.3, 0.05, 0.8, 0.07);
  for (double v : {5.0, 15.0, 30.0}) {
    for (double kappa : {1.0 / 500.0, -1.0 / 250.0}) {
      const Vec4 with_ff = equilibrium(p, k, v, kappa, feedforward_front_angle_rad(p, k, v, kappa));
      EXPECT_NEAR(with_ff(0), 0.0, 1e-12) << v << " " << kappa;
      // The steady heading error is minus the sideslip (docs/theory.md, section 5).
      EXPECT_NEAR(with_ff(2), -steady_state_sideslip_rad(p, kappa, v), 1e-12);
      const Vec4 without = equilibrium(p, k, v, kappa, 0.0);
      EXPECT_GT(std::fabs(without(0)), 1e-3) << v << " " << kappa;
    }
  }
}

}  // namespace
}  // namespace latctl::core
