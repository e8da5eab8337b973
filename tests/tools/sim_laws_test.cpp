// The baseline laws against closed forms on simple geometry (Stanley's published terms and its feedforward against
// the bicycle model's steady turn, Apollo's scheduled Q and look-ahead), Apollo's feedforward against its formula
// with the literal MKZ numbers, and the property that lets the simulator reuse tools/lqr's Apollo-style solver:
// from P0 = Q the Riccati increments are positive semidefinite, so Apollo's stop test |max(P_next - P)| equals
// max |P_next - P|.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "latctl/core/model.hpp"
#include "latctl/lqr/apollo_style.hpp"
#include "latctl/lqr/lqr.hpp"
#include "latctl/sim/control_laws.hpp"

namespace latctl::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

core::VehicleParams mkz() {
  core::VehicleParams p;
  p.mass_kg = 2080.0;
  p.yaw_inertia_kgm2 = 4208.0;
  p.lf_m = 1.4224;
  p.lr_m = 1.4224;
  p.cf_axle_n_per_rad = 155494.663;
  p.cr_axle_n_per_rad = 155494.663;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 470.0 * kPi / 180.0;
  p.max_swa_rate_rad_s = 490.0 * kPi / 180.0;
  return p;
}

TEST(NearestPoint, OnAParabolaMatchesTheStationaryCondition) {
  const core::LanePolynomial p{0.5, 0.02, 0.004, 0.0};
  double x = 0.0;
  ASSERT_TRUE(nearest_point_x(p, 3.0, 0.0, &x));
  // (x - px) + (y(x) - py) y'(x) = 0 at the foot point.
  EXPECT_NEAR((x - 3.0) + p.y(x) * p.dy(x), 0.0, 1e-12);
  // Straight line y = c0: foot point straight abeam, offset exactly -c0 (point right of the line).
  const core::LanePolynomial line{1.2, 0.0, 0.0, 0.0};
  ASSERT_TRUE(nearest_point_x(line, 1.4, 0.0, &x));
  EXPECT_NEAR(x, 1.4, 1e-12);
  EXPECT_NEAR(signed_offset(line, x, 1.4, 0.0), -1.2, 1e-12);
}

// The law's geometric terms alone: the steering-delay damping (on in the tuned defaults) set to 0.
StanleyParams undamped(double gain_k) {
  StanleyParams p{gain_k};
  p.steer_damping = 0.0;
  return p;
}

TEST(Stanley, StraightOffsetLineIsAtanOfGainTimesOffsetOverSoftenedSpeed) {
  StanleyLaw law(mkz(), undamped(0.5));
  const core::LanePolynomial centre{-0.4, 0.0, 0.0, 0.0};  // centre 0.4 m to the right: vehicle left of it
  core::LawInput in;
  in.speed_mps = 20.0;
  in.centre = &centre;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.delta_rad, std::atan(0.5 * -0.4 / (1.0 + 20.0)), 1e-12);  // steers right; k_soft = 1 m/s
  EXPECT_NEAR(out.e_d_m, 0.4, 1e-12);
  // At standstill the soft speed keeps the term finite: atan(k e / k_soft).
  in.speed_mps = 0.0;
  EXPECT_NEAR(law.steer(in).delta_rad, std::atan(0.5 * -0.4 / 1.0), 1e-12);
}

// Hoffmann et al.'s damping terms on a straight line: yaw-rate damping k_yaw (v kappa - r) with kappa = 0, then the
// steering-delay damping u = (delta + k_steer delta_meas) / (1 + k_steer).
TEST(Stanley, YawRateAndSteeringDelayDampingAsPublished) {
  StanleyParams p;
  p.gain_k = 0.5;
  p.yaw_damping_s = 0.2;
  p.steer_damping = 1.0;
  StanleyLaw law(mkz(), p);
  const core::LanePolynomial centre{-0.4, 0.0, 0.0, 0.0};
  core::LawInput in;
  in.speed_mps = 20.0;
  in.yaw_rate_rad_s = 0.05;
  in.swa_meas_rad = 0.16;  // 0.01 rad at the front wheel (ratio 16)
  in.centre = &centre;
  const double delta = std::atan(0.5 * -0.4 / 21.0) + 0.2 * (0.0 - 0.05);
  EXPECT_NEAR(law.steer(in).delta_rad, (delta + 1.0 * 0.01) / 2.0, 1e-12);
}

// With the feedforward, a car in the steady turn of the bicycle model (front axle on the line, e = 0) is commanded
// exactly the steady wheel angle (L + Kv v^2) kappa: the body's angle to the tangent at the front axle is
// -(vy + lf r) / v with vy = r (lr - lf m v^2 / (Cr L)) (docs/plant.md) and r = v kappa, and the feedforward adds
// the front tyre's slip angle m v^2 kappa lr / (Cf L).
TEST(Stanley, TheCurvatureFeedforwardHoldsTheBicycleModelsSteadyTurn) {
  core::VehicleParams car = mkz();
  car.cf_axle_n_per_rad = 120000.0;  // an understeering car: Kv > 0
  const double l = car.wheelbase_m();
  const double kv =
      car.lr_m * car.mass_kg / (car.cf_axle_n_per_rad * l) - car.lf_m * car.mass_kg / (car.cr_axle_n_per_rad * l);
  ASSERT_GT(kv, 0.0);
  StanleyParams p;
  p.gain_k = 2.0;
  p.yaw_damping_s = 0.3;
  p.steer_damping = 0.0;  // the law's own angle (no blend with a measured angle)
  StanleyLaw law(car, p);
  const double v = 25.0;
  const double kappa = 1.0 / 400.0;
  const double r = v * kappa;
  const double vy = r * (car.lr_m - car.lf_m * car.mass_kg * v * v / (car.cr_axle_n_per_rad * l));
  const double t = std::tan((vy + car.lf_m * r) / v);  // the line's slope at the front axle, vehicle frame
  const double lf = car.lf_m;
  // y(x) through (lf, 0) with slope t and second derivative kappa there.
  const core::LanePolynomial centre{-lf * t + 0.5 * kappa * lf * lf, t - kappa * lf, 0.5 * kappa, 0.0};
  core::LawInput in;
  in.speed_mps = v;
  in.yaw_rate_rad_s = v * centre.curvature(lf);
  in.centre = &centre;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.delta_ff_rad, car.mass_kg * v * v * centre.curvature(lf) * car.lr_m / (car.cf_axle_n_per_rad * l),
              1e-12);
  // (1 + t^2)^-1.5 in the curvature and atan(t) against t leave a relative 1e-4.
  EXPECT_NEAR(out.delta_rad, (l + kv * v * v) * kappa, 1e-4 * (l + kv * v * v) * kappa);
}

TEST(Stanley, HeadingTermOnAParallelTiltedLine) {
  // Centre through the front axle at 0.05 rad to the vehicle: no offset at the foot point (which is the axle
  // itself for a line through it), delta = the line's heading.
  StanleyLaw law(mkz(), undamped(2.0));
  const double lf = 1.4224;
  const core::LanePolynomial centre{-0.05 * lf, 0.05, 0.0, 0.0};
  core::LawInput in;
  in.speed_mps = 15.0;
  in.centre = &centre;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.delta_rad, std::atan(0.05), 1e-12);
}

TEST(PurePursuit, StraightOffsetLineClosedForm) {
  // Line y = c0, rear axle at (-lr, 0): the look-ahead point lies at distance L_d, sin(alpha) = c0 / L_d,
  // delta = atan(2 L c0 / L_d^2).
  PurePursuitLaw law(mkz(), PurePursuitParams{5.0, 0.75});
  const core::LanePolynomial centre{0.3, 0.0, 0.0, 0.0};
  core::LawInput in;
  in.speed_mps = 20.0;  // L_d = 15 m
  in.centre = &centre;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.delta_rad, std::atan(2.0 * 2.8448 * 0.3 / (15.0 * 15.0)), 1e-10);
  in.speed_mps = 4.0;  // 0.75 * 4 = 3 < L_min: L_d = 5 m
  EXPECT_NEAR(law.steer(in).delta_rad, std::atan(2.0 * 2.8448 * 0.3 / 25.0), 1e-10);
}

TEST(PurePursuit, RearAxleOnACircleSteersTheCircleKinematically) {
  // A circle of radius R through the rear axle, tangent to the vehicle there: every point on it at chord L_d from
  // the axle has sin(alpha) = L_d / (2 R), so delta = atan(L / R). The lane model is the cubic Taylor expansion of the
  // circle about the CG's abscissa; R = 400 m keeps the truncation far below the tolerance.
  const double r = 400.0;
  const double lr = 1.4224;
  // y(x) = R - sqrt(R^2 - (x + lr)^2) expanded around x = 0: with u = x + lr, y = u^2/(2R) + u^4/(8R^3) + ...
  // Coefficients of the cubic in x from u^2/(2R): c0 = lr^2/(2R), c1 = lr/R, c2 = 1/(2R), c3 = 0 (quartic dropped).
  const core::LanePolynomial centre{lr * lr / (2.0 * r), lr / r, 1.0 / (2.0 * r), 0.0};
  PurePursuitLaw law(mkz(), PurePursuitParams{5.0, 0.75});
  core::LawInput in;
  in.speed_mps = 20.0;
  in.centre = &centre;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.delta_rad, std::atan(2.8448 / r), 5e-6);
}

TEST(Apollo, FeedforwardIsApollosFormulaWithTheExtraHalf) {
  // lat_controller.cc ComputeFeedForward: kv = lr m / 2 / cf / L - lf m / 2 / cr / L (cf, cr per axle);
  // ff = L k + kv v^2 k - k3 (lr k - lf m v^2 k / 2 / cr / L). MKZ: kv = 0 (symmetric), so
  // ff = L k - k3 (lr k - lf m v^2 k / (2 cr L)).
  const double k = 1.0 / 500.0;
  const double v = 25.0;
  const double k3 = 0.8;
  const double want = 2.8448 * k - k3 * (1.4224 * k - 1.4224 * 2080.0 * v * v * k / (2.0 * 155494.663 * 2.8448));
  EXPECT_NEAR(apollo_feedforward_rad(mkz(), k3, v, k), want, 1e-15);
  // The firmware's (theory section 5) has the k3 term's sideslip part twice as large; they differ by
  // k3 lf m v^2 k / (2 Cr L) here.
  const double correct = 2.8448 * k - k3 * (1.4224 * k - 1.4224 * 2080.0 * v * v * k / (155494.663 * 2.8448));
  EXPECT_NEAR(want - correct, -k3 * 1.4224 * 2080.0 * v * v * k / (2.0 * 155494.663 * 2.8448), 1e-15);
}

TEST(Apollo, StraightRoadErrorsAndSigns) {
  ApolloLaw law(mkz(), ApolloParams{});
  const core::LanePolynomial centre{-0.5, 0.0, 0.0, 0.0};  // vehicle 0.5 m left of the centre
  core::LawInput in;
  in.speed_mps = 20.0;
  in.centre = &centre;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.e_d_m, 0.5, 1e-12);
  EXPECT_NEAR(out.e_phi_rad, 0.0, 1e-15);
  EXPECT_LT(out.delta_rad, 0.0);                       // steers right, towards the centre
  EXPECT_NEAR(out.delta_rad, -out.k(0) * 0.5, 1e-12);  // only the e_d term: e_d_dot = v sin 0 = 0, e_phi_dot = 0
  EXPECT_EQ(law.stats().solves, 1u);
}

TEST(Apollo, RiccatiIncrementsFromQArePositiveSemidefinite) {
  // R(P) is monotone and R(0) = Q, so starting at P0 = Q gives P1 >= P0 and by induction P_{k+1} >= P_k. For a PSD
  // increment D, |D_ij| <= sqrt(D_ii D_jj) <= max_i D_ii = max_ij D_ij: Apollo's fabs(maxCoeff(D)) is max |D|.
  const std::array<double, 4> q{1.0, 1.0, 1.0, 1.0};
  for (double v : {1.0, 4.0, 10.0, 20.0, 35.0}) {
    const lqr::DiscreteModel dm = lqr::discretize(core::error_model(mkz(), v), 0.01, config::Discretization::kTustin);
    core::Mat4 p = core::Mat4::Zero();
    for (int i = 0; i < 4; ++i) p(i, i) = q[static_cast<std::size_t>(i)];
    for (int it = 0; it < 150; ++it) {
      const core::Mat4 next = lqr::riccati_step(dm, p, q, 10.0);
      const core::Mat4 d = next - p;
      const double scale = std::max(1.0, d.cwiseAbs().maxCoeff());
      EXPECT_NEAR(std::fabs(d.maxCoeff()), d.cwiseAbs().maxCoeff(), 1e-9 * scale) << "v " << v << " iteration " << it;
      const Eigen::SelfAdjointEigenSolver<core::Mat4> eig(0.5 * (d + d.transpose()));
      EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * scale) << "v " << v << " iteration " << it;
      p = next;
    }
  }
}

// Apollo's control_conf.pb.txt: matrix_q 0.05, 0, 1, 0; lat_err_gain_scheduler 1.0, 0.6, 0.2, 0.1, 0.05 and
// heading_err_gain_scheduler 1.0, 0.6, 0.4, 0.2, 0.1 at 4, 8, 12, 20, 25 m/s; R the identity.
TEST(Apollo, SolvesWithApollosScheduledQAndUnitR) {
  ApolloLaw law(mkz(), ApolloParams{});
  // The interpolating spline passes through the knots and holds the end values outside them.
  const double knots[] = {4.0, 8.0, 12.0, 20.0, 25.0};
  const double lat[] = {1.0, 0.6, 0.2, 0.1, 0.05};
  const double head[] = {1.0, 0.6, 0.4, 0.2, 0.1};
  for (int i = 0; i < 5; ++i) {
    const std::array<double, 4> q = law.q_at(knots[i]);
    EXPECT_NEAR(q[0], 0.05 * lat[i], 1e-9) << knots[i];
    EXPECT_EQ(q[1], 0.0);
    EXPECT_NEAR(q[2], 1.0 * head[i], 1e-9) << knots[i];
    EXPECT_EQ(q[3], 0.0);
  }
  EXPECT_EQ(law.q_at(1.0)[0], law.q_at(4.0)[0]);
  EXPECT_EQ(law.q_at(35.0)[2], law.q_at(25.0)[2]);
  const core::LanePolynomial centre{0.0, 0.0, 0.0, 0.0};
  core::LawInput in;
  in.centre = &centre;
  in.speed_mps = 20.0;
  const LawOutput out = law.steer(in);
  const lqr::ApolloStyleResult want = lqr::apollo_style_solve(
      lqr::discretize(core::error_model(mkz(), 20.0), 0.01, config::Discretization::kTustin), law.q_at(20.0), 1.0);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(out.k(i), want.k(i)) << i;
}

// ComputeLateralErrors with the look-ahead on a straight line at an angle: the heading error is the same at the
// look-ahead point, the lateral error grows by L_a sin(e2); e1_dot = v sin(e2), e2_dot = r (kappa = 0).
TEST(Apollo, TheLookAheadExtrapolatesTheLateralError) {
  ApolloLaw law(mkz(), ApolloParams{});
  const double slope = -0.03;  // the line turns right relative to the vehicle: heading error +atan(0.03)
  const core::LanePolynomial centre{-0.2, slope, 0.0, 0.0};
  core::LawInput in;
  in.centre = &centre;
  in.speed_mps = 20.0;
  in.yaw_rate_rad_s = 0.01;
  const LawOutput out = law.steer(in);
  ASSERT_TRUE(out.valid);
  const double e2 = std::atan(0.03);
  const double e1 = 0.2 * std::cos(e2);  // distance from the CG to the line
  EXPECT_NEAR(out.e_d_m, e1, 1e-12);
  EXPECT_NEAR(out.e_phi_rad, e2, 1e-12);
  const double e1_la = e1 + 1.4224 * std::sin(e2);
  EXPECT_NEAR(out.delta_rad, -(out.k(0) * e1_la + out.k(1) * 20.0 * std::sin(e2) + out.k(2) * e2 + out.k(3) * 0.01),
              1e-12);
}

TEST(BaselineLaw, TheCommandIsTheFrontWheelAngleTimesTheRatioWithoutAnInnerLoop) {
  StanleyLaw law(mkz(), undamped(0.5));  // the measured angle does not enter
  const core::LanePolynomial centre{-0.4, 0.0, 0.0, 0.0};
  core::LawInput in;
  in.speed_mps = 20.0;
  in.swa_meas_rad = 0.3;  // no inner loop (and no steering damping): the measured angle does not enter
  in.centre = &centre;
  const core::LawReference r = law.compute(in);
  ASSERT_TRUE(r.valid);
  ASSERT_TRUE(r.finite);
  EXPECT_NEAR(r.swa_cmd_rad, 16.0 * std::atan(0.5 * -0.4 / 21.0), 1e-12);
  core::Diagnostics d;
  law.after_limit(core::LawFeedback{}, d);
  EXPECT_NEAR(d.e_d_m, 0.4, 1e-12);
  EXPECT_NEAR(d.swa_ref_deg, r.swa_cmd_rad * 180.0 / kPi, 1e-9);
  in.centre = nullptr;
  const core::LawReference none = law.compute(in);
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.swa_cmd_rad, 0.0);
}

TEST(Apollo, AModelThatCannotBeDiscretisedGivesNoCommandAndIsCounted) {
  ApolloParams p;
  p.lqr.period_s = std::nan("");  // discretize() refuses it (an exception inside the law would end the run)
  ApolloLaw law(mkz(), p);
  const core::LanePolynomial centre{0.1, 0.0, 0.0, 0.0};
  core::LawInput in;
  in.centre = &centre;
  in.speed_mps = 20.0;
  const core::LawReference r = law.compute(in);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(law.stats().failed, 1u);
  EXPECT_EQ(law.stats().solves, 0u);
}

TEST(Apollo, UnconvergedAtLowSpeedConvergedAtHighSpeed) {
  // The reason the firmware does not do this online: at low speed 150 iterations do not reach the tolerance.
  ApolloLaw law(mkz(), ApolloParams{});
  const core::LanePolynomial centre{0.0, 0.0, 0.0, 0.0};
  core::LawInput in;
  in.centre = &centre;
  in.speed_mps = 2.0;
  (void)law.steer(in);
  EXPECT_EQ(law.stats().unconverged, 1u);
  EXPECT_EQ(law.stats().max_iterations_used, 150);
  const lqr::ApolloStyleResult direct = lqr::apollo_style_solve(
      lqr::discretize(core::error_model(mkz(), 2.0), 0.01, config::Discretization::kTustin), law.q_at(2.0), 1.0);
  EXPECT_FALSE(direct.converged);
}

}  // namespace
}  // namespace latctl::sim
