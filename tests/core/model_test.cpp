// The error model against the single-track physics it comes from (docs/theory.md, sections 2-3), derived here
// independently: tyre forces from slip angles, then the error-state derivatives from Newton's equations.
#include <gtest/gtest.h>

#include <random>

#include "latctl/core/model.hpp"

namespace latctl::core {
namespace {

VehicleParams rajamani() {  // asymmetric (lf != lr), so every coupling term is non-zero
  VehicleParams p;
  p.mass_kg = 1573.0;
  p.yaw_inertia_kgm2 = 2873.0;
  p.lf_m = 1.1;
  p.lr_m = 1.58;
  p.cf_axle_n_per_rad = 160000.0;
  p.cr_axle_n_per_rad = 150000.0;
  return p;
}

// d/dt of [e1, e1_dot, e2, e2_dot] for a road of constant yaw-rate demand psi_dot_des, from the physics:
// e2 = psi - psi_des, e1_dot = vy + vx e2 (small angles), so vy = e1_dot - vx e2 and r = e2_dot + psi_dot_des.
Vec4 physics(const VehicleParams& p, double vx, const Vec4& e, double delta, double psi_dot_des) {
  const double vy = e(1) - vx * e(2);
  const double r = e(3) + psi_dot_des;
  const double alpha_f = delta - (vy + p.lf_m * r) / vx;  // front slip angle
  const double alpha_r = -(vy - p.lr_m * r) / vx;         // rear slip angle
  const double fyf = p.cf_axle_n_per_rad * alpha_f;       // per-axle stiffness = 2 C_alpha
  const double fyr = p.cr_axle_n_per_rad * alpha_r;
  const double vy_dot = (fyf + fyr) / p.mass_kg - vx * r;
  const double r_dot = (p.lf_m * fyf - p.lr_m * fyr) / p.yaw_inertia_kgm2;
  // e1_ddot = vy_dot + vx e2_dot (vx constant); e2_ddot = r_dot (psi_dot_des constant).
  return Vec4(e(1), vy_dot + vx * (r - psi_dot_des), e(3), r_dot);
}

TEST(ErrorModel, MatchesSingleTrackPhysicsAtEverySpeed) {
  const VehicleParams p = rajamani();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double vx : {1.0, 3.0, 10.0, 25.0, 40.0}) {
    const ErrorModel m = error_model(p, vx);
    for (int trial = 0; trial < 50; ++trial) {
      const Vec4 e(u(rng), u(rng), 0.1 * u(rng), 0.1 * u(rng));
      const double delta = 0.05 * u(rng);
      const double psi_dot_des = vx * 0.01 * u(rng);  // curvature up to 1/100 m
      const Vec4 expected = physics(p, vx, e, delta, psi_dot_des);
      const Vec4 got = m.a * e + m.b1 * delta + m.b2 * psi_dot_des;
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(got(i), expected(i), 1e-9 * (1.0 + std::abs(expected(i)))) << "vx=" << vx << " row " << i;
      }
    }
  }
}

TEST(ErrorModel, HandValuesForTheSymmetricLincoln) {
  // lf = lr and cf = cr: the cross-coupling terms (cf lf - cr lr) vanish exactly.
  VehicleParams p;
  p.mass_kg = 2080.0;
  p.yaw_inertia_kgm2 = 4208.0;
  p.lf_m = p.lr_m = 1.4224;
  p.cf_axle_n_per_rad = p.cr_axle_n_per_rad = 155494.663;
  const ErrorModel m = error_model(p, 10.0);
  EXPECT_DOUBLE_EQ(m.a(1, 1), -2.0 * 155494.663 / 20800.0);
  EXPECT_DOUBLE_EQ(m.a(1, 2), 2.0 * 155494.663 / 2080.0);
  EXPECT_DOUBLE_EQ(m.a(1, 3), 0.0);
  EXPECT_DOUBLE_EQ(m.a(3, 1), 0.0);
  EXPECT_DOUBLE_EQ(m.a(3, 2), 0.0);
  EXPECT_DOUBLE_EQ(m.a(3, 3), -2.0 * 155494.663 * 1.4224 * 1.4224 / (4208.0 * 10.0));
  EXPECT_DOUBLE_EQ(m.b1(1), 155494.663 / 2080.0);
  EXPECT_DOUBLE_EQ(m.b1(3), 155494.663 * 1.4224 / 4208.0);
  EXPECT_DOUBLE_EQ(m.b2(1), -10.0);
  EXPECT_DOUBLE_EQ(m.b2(3), m.a(3, 3));
  EXPECT_EQ(m.a(0, 1), 1.0);
  EXPECT_EQ(m.a(2, 3), 1.0);
}

}  // namespace
}  // namespace latctl::core
