// Tyre and single-track vehicle against bicycle theory: magic-formula slope and peak, static loads, steady-state
// cornering at small lateral acceleration vs delta = kappa (L + Kv v^2), saturation at mu g, the low-speed
// kinematic mode, and convergence of the RK4 integration.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/plant/single_track.hpp"
#include "latctl/plant/tyre.hpp"

namespace latctl::plant {
namespace {

constexpr double kG = 9.80665;

// Rajamani's sedan (firmware/config/vehicles/rajamani_sedan.toml): understeering (Kv > 0), so the speed term of the
// steady state is visible.
core::VehicleParams sedan() {
  core::VehicleParams p;
  p.mass_kg = 1573.0;
  p.yaw_inertia_kgm2 = 2873.0;
  p.lf_m = 1.1;
  p.lr_m = 1.58;
  p.cf_axle_n_per_rad = 160000.0;
  p.cr_axle_n_per_rad = 160000.0;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 500.0 * 3.14159265358979323846 / 180.0;
  p.max_swa_rate_rad_s = 400.0 * 3.14159265358979323846 / 180.0;
  return p;
}

TEST(Tyre, SlopeAtZeroSlipIsTheCorneringStiffness) {
  for (const double e : {-2.0, 0.0, 0.7}) {
    const AxleTyre t(155494.663, 10200.0, 1.0, TyreShape{1.3, e});
    const double h = 1e-7;
    EXPECT_NEAR((t.force_n(h) - t.force_n(-h)) / (2.0 * h), 155494.663, 1e-4 * 155494.663) << "E=" << e;
  }
}

TEST(Tyre, PeakIsMuTimesLoadAndForceIsOdd) {
  const double fz = 9000.0;
  for (const double mu : {0.3, 1.0}) {
    const AxleTyre t(160000.0, fz, mu, TyreShape{1.3, 0.0});
    double peak = 0.0;
    for (double a = 0.0; a < 0.8; a += 1e-5) peak = std::max(peak, t.force_n(a));
    EXPECT_NEAR(peak, mu * fz, 1e-6 * mu * fz);
    EXPECT_LE(peak, mu * fz);
    // Past the peak the force falls towards D sin(C pi / 2).
    EXPECT_NEAR(t.force_n(1.5), mu * fz * std::sin(1.3 * std::atan(t.stiffness_factor_b() * 1.5)), 1e-9 * fz);
    for (const double a : {0.01, 0.1, 0.5}) EXPECT_DOUBLE_EQ(t.force_n(-a), -t.force_n(a));
  }
}

TEST(SingleTrack, NormalLoadsFollowTheStaticWeightDistribution) {
  const SingleTrack st(sedan(), SingleTrackOptions{});
  EXPECT_NEAR(st.front_normal_load_n(), 1573.0 * kG * 1.58 / 2.68, 1e-9);
  EXPECT_NEAR(st.rear_normal_load_n(), 1573.0 * kG * 1.1 / 2.68, 1e-9);
  EXPECT_NEAR(st.front_tyre().peak_force_n(), st.front_normal_load_n(), 1e-9);
}

// Holds delta for `seconds` at speed v from straight running; returns the final state.
VehicleState hold_steer(const SingleTrack& st, double v, double delta, double seconds, double dt = 1e-3) {
  VehicleState s;
  s.vx_mps = v;
  const auto n = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < n; ++i) s = st.step(s, dt, delta, delta, v);
  return s;
}

TEST(SingleTrack, SteadyCorneringMatchesTheLinearBicycleAtSmallLateralAcceleration) {
  const core::VehicleParams p = sedan();
  const double l = p.lf_m + p.lr_m;
  // Understeer gradient written out from docs/theory.md, section 5 (per-axle stiffness).
  const double kv = p.lr_m * p.mass_kg / (p.cf_axle_n_per_rad * l) - p.lf_m * p.mass_kg / (p.cr_axle_n_per_rad * l);
  ASSERT_GT(kv, 1e-3);
  const SingleTrack st(p, SingleTrackOptions{});
  for (const double v : {10.0, 20.0, 30.0}) {
    const double ay = 0.5;  // m/s^2: the tyres are within 0.1 % of linear here
    const double kappa = ay / (v * v);
    const double delta = kappa * (l + kv * v * v);
    const VehicleState s = hold_steer(st, v, delta, 8.0);
    const double r_expected = v * kappa;
    // Steady sideslip of the linear model: vy = r (lr - lf m v^2 / (Cr L)).
    const double vy_expected = r_expected * (p.lr_m - p.lf_m * p.mass_kg * v * v / (p.cr_axle_n_per_rad * l));
    EXPECT_NEAR(s.r_rad_s, r_expected, 2e-3 * r_expected) << "v=" << v;
    EXPECT_NEAR(s.vy_mps, vy_expected, 2e-3 * std::abs(r_expected) * l) << "v=" << v;
    EXPECT_NEAR(st.forces(s, delta).lateral_accel_mps2, ay, 2e-3 * ay) << "v=" << v;
  }
}

TEST(SingleTrack, NeutralSteerCarNeedsOnlyTheAckermannAngle) {
  core::VehicleParams p = sedan();
  p.lf_m = p.lr_m = 1.4224;  // MKZ-like: equal axles, equal stiffness -> Kv = 0
  const SingleTrack st(p, SingleTrackOptions{});
  const double v = 25.0;
  const double kappa = 1.0 / 1000.0;
  const VehicleState s = hold_steer(st, v, kappa * 2.0 * 1.4224, 8.0);
  EXPECT_NEAR(s.r_rad_s, v * kappa, 2e-3 * v * kappa);
}

TEST(SingleTrack, LateralAccelerationSaturatesAtMuG) {
  for (const double mu : {1.0, 0.5}) {
    SingleTrackOptions o;
    o.friction_coefficient = mu;
    const SingleTrack st(sedan(), o);
    VehicleState s;
    s.vx_mps = 20.0;
    double max_ay = 0.0;
    // 0.2 rad at the wheels: a linear tyre would ask for v^2 delta / (L + Kv v^2) = 24 m/s^2.
    for (int i = 0; i < 5000; ++i) {
      s = st.step(s, 1e-3, 0.2, 0.2, 20.0);
      max_ay = std::max(max_ay, std::abs(st.forces(s, 0.2).lateral_accel_mps2));
    }
    EXPECT_LE(max_ay, mu * kG * (1.0 + 1e-12)) << "mu=" << mu;
    EXPECT_GT(max_ay, 0.8 * mu * kG) << "mu=" << mu;
  }
}

TEST(SingleTrack, FollowsTheKinematicBicycleBelowTheLowSpeedThreshold) {
  const core::VehicleParams p = sedan();
  const SingleTrack st(p, SingleTrackOptions{});
  const double v = 0.5;
  const double delta = 0.3;
  const VehicleState s = hold_steer(st, v, delta, 2.0);
  EXPECT_NEAR(s.r_rad_s, v * std::tan(delta) / 2.68, 1e-12);
  EXPECT_NEAR(s.vy_mps, v * 1.58 * std::tan(delta) / 2.68, 1e-12);
  EXPECT_NEAR(s.psi_rad, 2.0 * v * std::tan(delta) / 2.68, 1e-9);
  // The circle of the rear axle: radius L / tan(delta) around a centre abeam the rear axle.
  EXPECT_TRUE(std::isfinite(s.x_m) && std::isfinite(s.y_m));
}

TEST(SingleTrack, CrosswindPushesAtItsCentreOfPressureAndABankPullsDownhill) {
  const core::VehicleParams v = sedan();
  SingleTrackOptions o;
  o.side_load.crosswind_force_n = 800.0;
  o.side_load.crosswind_arm_m = 0.4;
  SingleTrack wind(v, o);
  VehicleState s;
  s.vx_mps = 20.0;
  // Straight, wheel centred, no slip: only the wind acts. vy_dot = F / m, r_dot = F arm / Iz (hand calculation).
  const VehicleState dw = wind.derivative(s, 0.0, 0.0);
  EXPECT_NEAR(dw.vy_mps, 800.0 / 1573.0, 1e-12);
  EXPECT_NEAR(dw.r_rad_s, 800.0 * 0.4 / 2873.0, 1e-12);
  EXPECT_NEAR(wind.forces(s, 0.0).lateral_accel_mps2, 800.0 / 1573.0, 1e-12);

  SingleTrackOptions b;
  b.side_load.bank_slope = 0.04;  // left edge 4 % higher: gravity pulls right
  SingleTrack bank(v, b);
  const VehicleState db = bank.derivative(s, 0.0, 0.0);
  EXPECT_NEAR(db.vy_mps, -kG * 0.04 / std::sqrt(1.0 + 0.04 * 0.04), 1e-12);
  EXPECT_EQ(db.r_rad_s, 0.0);
}

TEST(SingleTrack, StandstillStaysFinite) {
  const SingleTrack st(sedan(), SingleTrackOptions{});
  const VehicleState s = hold_steer(st, 0.0, 0.4, 1.0);
  EXPECT_EQ(s.x_m, 0.0);
  EXPECT_EQ(s.r_rad_s, 0.0);
}

TEST(SingleTrack, Rk4ConvergesWithTheStepSize) {
  // A 1 Hz steering sine at 25 m/s: the 1 kHz solution agrees with a 16 kHz one to far below a millimetre.
  const SingleTrack st(sedan(), SingleTrackOptions{});
  auto run = [&](double dt) {
    VehicleState s;
    s.vx_mps = 25.0;
    const auto n = static_cast<int>(std::lround(4.0 / dt));
    for (int i = 0; i < n; ++i) {
      const double d0 = 0.02 * std::sin(2.0 * 3.14159265358979323846 * i * dt);
      const double d1 = 0.02 * std::sin(2.0 * 3.14159265358979323846 * (i + 1) * dt);
      s = st.step(s, dt, d0, d1, 25.0);
    }
    return s;
  };
  const VehicleState coarse = run(1e-3);
  const VehicleState fine = run(1.0 / 16000.0);
  EXPECT_NEAR(coarse.y_m, fine.y_m, 1e-5);
  EXPECT_NEAR(coarse.psi_rad, fine.psi_rad, 1e-7);
  // The wheel angle is interpolated linearly inside each step (as the EPS delivers it), an O(dt^2) input error of
  // ~1e-7 rad at 1 kHz for this sine: the states agree to that order, not to RK4's O(dt^4).
  EXPECT_NEAR(coarse.r_rad_s, fine.r_rad_s, 1e-6);
  EXPECT_GT(std::abs(fine.y_m), 0.5);  // the manoeuvre actually moved the car
}

}  // namespace
}  // namespace latctl::plant
