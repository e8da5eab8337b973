// core::LqrLaw on its own, against hand calculations from the formulas of docs/controller.md: the error at the
// preview point, u = -K e, the curvature feedforward, the inner angle loop, the return path the LQR tracks outside
// ACTIVE, integral action (and where it freezes), the angle loop's anti-windup, and configure()'s table checks.
#include <gtest/gtest.h>

#include <cmath>

#include "controller_test_support.hpp"
#include "latctl/core/lqr_law.hpp"

namespace latctl::core {
namespace {

using testing::constant_table;
using testing::mkz;

constexpr GainRow kK{0.1, 0.02, 0.5, 0.03};
constexpr double kDt = 0.01;

ControllerParams plain_params() {
  ControllerParams p;
  p.return_path_enabled = false;
  p.integral_time_s = 0.0;
  p.reference_filter_time_s = 0.0;  // the reference's low-pass has a test of its own
  return p;
}

LawInput input(const LanePolynomial* centre, double speed, double yaw_rate, double swa_meas, Mode previous) {
  LawInput in;
  in.dt_s = kDt;
  in.speed_mps = speed;
  in.yaw_rate_rad_s = yaw_rate;
  in.swa_meas_rad = swa_meas;
  in.centre = centre;
  in.previous_mode = previous;
  return in;
}

LawFeedback sent_active(double u, double sent, bool rate_limited = false) {
  LawFeedback fb;
  fb.mode = Mode::kActive;
  fb.sent = true;
  fb.u_rad = u;
  fb.limited.swa_rad = sent;
  fb.limited.rate_limited = rate_limited;
  fb.dt_s = kDt;
  return fb;
}

TEST(LqrLaw, StraightOffsetIsMinusKeThroughTheInnerLoop) {
  const ControllerParams p = plain_params();
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, constant_table(kK)), ConfigureStatus::kOk);
  // Centre 0.3 m to the right of a straight lane: e = [0.3, 0, 0, 0] at any preview distance.
  const LanePolynomial centre{-0.3, 0.0, 0.0, 0.0};
  const double meas = 0.05;
  const LawReference r = law.compute(input(&centre, 20.0, 0.0, meas, Mode::kActive));
  ASSERT_TRUE(r.valid);
  ASSERT_TRUE(r.finite);
  const double ref = -0.1 * 0.3 * 16.0;                   // -k1 e_d, front wheel -> steering wheel (ratio 16)
  const double u = ref + p.angle_loop_kp * (ref - meas);  // empty integrator
  EXPECT_NEAR(r.swa_cmd_rad, u, 1e-12);
  Diagnostics d;
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d);
  EXPECT_NEAR(d.e_d_m, 0.3, 1e-12);
  EXPECT_NEAR(d.delta_fb_rad, -0.03, 1e-12);
  EXPECT_EQ(d.delta_ff_rad, 0.0);
  EXPECT_NEAR(d.swa_ref_deg, ref * 180.0 / kPi, 1e-9);
  EXPECT_EQ(d.k[0], 0.1);
}

TEST(LqrLaw, OnTheCentreOfACurveTheCommandIsTheFeedforwardLessTheSideslipFeedback) {
  ControllerParams p = plain_params();
  p.preview_time_s = 0.0;  // the reference point is the vehicle's own
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, constant_table(kK)), ConfigureStatus::kOk);
  const VehicleParams v = mkz();
  const double kappa = 1.0 / 500.0;
  const double speed = 25.0;
  const LanePolynomial centre{0.0, 0.0, 0.5 * kappa, 0.0};  // through the CG, tangent, curvature kappa
  const LawReference r = law.compute(input(&centre, speed, kappa * speed, 0.0, Mode::kActive));
  ASSERT_TRUE(r.valid);
  // Steady cornering: beta = lr kappa - lf m v^2 kappa / (Cr L); e = [0, v beta, 0, 0].
  const double l = v.lf_m + v.lr_m;
  const double beta = v.lr_m * kappa - v.lf_m * v.mass_kg * speed * speed * kappa / (v.cr_axle_n_per_rad * l);
  const double kv = v.lr_m * v.mass_kg / (v.cf_axle_n_per_rad * l) - v.lf_m * v.mass_kg / (v.cr_axle_n_per_rad * l);
  const double fb = -kK[1] * speed * beta;
  const double ff = kappa * (l + kv * speed * speed) - kK[2] * beta;  // Rajamani eq. 3.12, per-axle stiffness
  const double ref = (fb + ff) * v.steering_ratio;
  EXPECT_NEAR(r.swa_cmd_rad, ref + p.angle_loop_kp * ref, 1e-12);
  Diagnostics d;
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d);
  EXPECT_NEAR(d.e_d_dot_mps, speed * beta, 1e-12);
  EXPECT_NEAR(d.delta_ff_rad, ff, 1e-12);
  EXPECT_NEAR(d.curvature_per_m, kappa, 1e-15);
}

TEST(LqrLaw, OutsideActiveTheReturnPathStartsWhereTheVehicleIs) {
  ControllerParams p = plain_params();
  p.return_path_enabled = true;
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, constant_table(kK)), ConfigureStatus::kOk);
  const LanePolynomial centre{-0.4, 0.0, 0.0, 0.0};
  // The engaging cycle (the supervisor was in STANDBY): the LQR tracks a path that starts at e_d, so no feedback.
  LawReference r = law.compute(input(&centre, 20.0, 0.0, 0.0, Mode::kStandby));
  EXPECT_NEAR(r.swa_cmd_rad, 0.0, 1e-15);
  Diagnostics d;
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d);
  const double r1 = d.return_path_offset_m;
  EXPECT_LT(r1, 0.4);  // the path moved towards the centre in the ACTIVE cycle
  EXPECT_GT(r1, 0.39);
  // Next cycle, ACTIVE: the feedback acts on the small difference to the path, not on the 0.4 m (which would be
  // -k1 * 0.4 = -0.04 rad).
  r = law.compute(input(&centre, 20.0, 0.0, 0.0, Mode::kActive));
  Diagnostics d2;
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d2);
  EXPECT_LT(d2.delta_fb_rad, 0.0);
  EXPECT_GT(d2.delta_fb_rad, -0.01 * 0.04);
}

TEST(LqrLaw, IntegralActionGrowsAtK1ETimesDtOverTiFreezesWhenLimitedAndIsZeroOutsideActive) {
  ControllerParams p = plain_params();
  p.integral_time_s = 4.0;
  p.feedforward_enabled = false;
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, constant_table(kK)), ConfigureStatus::kOk);
  const LanePolynomial centre{-0.3, 0.0, 0.0, 0.0};  // e_d = 0.3, inside the 0.5 m band
  Diagnostics d;
  for (int i = 0; i < 10; ++i) {
    const LawReference r = law.compute(input(&centre, 20.0, 0.0, 0.0, Mode::kActive));
    d = Diagnostics{};
    law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d);
  }
  const double step = -0.1 * 0.3 * kDt / 4.0;  // -k1 e dt / Ti
  EXPECT_NEAR(d.delta_int_rad, 10 * step, 1e-15);
  // The next reference carries it: (fb + integral) * ratio.
  LawReference r = law.compute(input(&centre, 20.0, 0.0, 0.0, Mode::kActive));
  d = Diagnostics{};
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad, /*rate_limited=*/true), d);
  EXPECT_NEAR(d.swa_ref_deg, (-0.03 + 10 * step) * 16.0 * 180.0 / kPi, 1e-9);
  EXPECT_NEAR(d.delta_int_rad, 10 * step, 1e-15) << "frozen while the rate limiter cuts the command";
  // RAMP_OUT (or any mode but ACTIVE): gone.
  r = law.compute(input(&centre, 20.0, 0.0, 0.0, Mode::kActive));
  LawFeedback ramp = sent_active(r.swa_cmd_rad, r.swa_cmd_rad);
  ramp.mode = Mode::kRampOut;
  law.after_limit(ramp, d);
  EXPECT_EQ(d.delta_int_rad, 0.0);
  // The clamp: 0.5 deg of front wheel.
  for (int i = 0; i < 20000; ++i) {
    r = law.compute(input(&centre, 20.0, 0.0, 0.0, Mode::kActive));
    law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d);
  }
  EXPECT_NEAR(d.delta_int_rad, -p.integral_limit_rad, 1e-15);
}

TEST(LqrLaw, AngleLoopIntegratesOnlyWhenTheLimiterLetsTheCommandThrough) {
  const ControllerParams p = plain_params();  // kp 0.1, ki 1/s
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, constant_table(kK)), ConfigureStatus::kOk);
  const LanePolynomial centre{-0.3, 0.0, 0.0, 0.0};
  const double meas = 0.0;
  const double ref = -0.1 * 0.3 * 16.0;
  const LawInput in = input(&centre, 20.0, 0.0, meas, Mode::kActive);
  LawReference r = law.compute(in);
  Diagnostics d;
  // Held back in the direction the error pushes (u < sent, error < 0): no integration.
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad + 0.01), d);
  EXPECT_NEAR(law.compute(in).swa_cmd_rad, ref + 0.1 * (ref - meas), 1e-12);
  // Let through: the integral moves by ki (ref - meas) dt.
  r = law.compute(in);
  law.after_limit(sent_active(r.swa_cmd_rad, r.swa_cmd_rad), d);
  EXPECT_NEAR(law.compute(in).swa_cmd_rad, ref + 0.1 * (ref - meas) + 1.0 * (ref - meas) * kDt, 1e-12);
  // Outside ACTIVE the loop empties, so the next engagement starts bumpless.
  LawFeedback standby;
  standby.mode = Mode::kStandby;
  law.after_limit(standby, d);
  EXPECT_NEAR(law.compute(in).swa_cmd_rad, ref + 0.1 * (ref - meas), 1e-12);
}

// The reference's low-pass: on the engage cycle the command is the unfiltered reference (bumpless); after a step
// of the reference, n cycles later it has moved by 1 - e^(-n dt / tau) of the step; a cycle without a centre, or with
// a non-finite reference, leaves the filter where it was.
TEST(LqrLaw, TheReferenceFilterIsAFirstOrderLagStartedAtTheEngageCyclesReference) {
  ControllerParams p = plain_params();
  p.reference_filter_time_s = 0.05;
  p.angle_loop_kp = 0.0;  // u = the reference itself
  p.angle_loop_ki_per_s = 0.0;
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, constant_table(kK)), ConfigureStatus::kOk);
  const LanePolynomial far{-0.3, 0.0, 0.0, 0.0};
  const LanePolynomial near{-0.1, 0.0, 0.0, 0.0};
  const double ref_far = -0.1 * 0.3 * 16.0;  // -k1 e_d through the ratio
  const double ref_near = -0.1 * 0.1 * 16.0;
  const LawReference engage = law.compute(input(&far, 20.0, 0.0, 0.0, Mode::kStandby));
  ASSERT_TRUE(engage.valid);
  EXPECT_NEAR(engage.swa_cmd_rad, ref_far, 1e-12);
  double u = 0.0;
  for (int n = 1; n <= 20; ++n) {
    u = law.compute(input(&near, 20.0, 0.0, 0.0, Mode::kActive)).swa_cmd_rad;
    const double expected = ref_near + (ref_far - ref_near) * std::exp(-n * kDt / 0.05);
    EXPECT_NEAR(u, expected, 1e-12) << "cycle " << n;
  }
  EXPECT_FALSE(law.compute(input(nullptr, 20.0, 0.0, 0.0, Mode::kActive)).valid);
  // A non-finite reference (here an estimated sensor offset) goes through as it is, and the state stays.
  LawInput bad = input(&near, 20.0, 0.0, 0.0, Mode::kActive);
  bad.estimated = true;
  bad.swa_offset_rad = std::nan("");
  EXPECT_TRUE(std::isnan(law.compute(bad).swa_cmd_rad));
  const double next = law.compute(input(&near, 20.0, 0.0, 0.0, Mode::kActive)).swa_cmd_rad;
  EXPECT_NEAR(next, ref_near + (u - ref_near) * std::exp(-kDt / 0.05), 1e-12);
  // Re-engaging starts from the reference again.
  EXPECT_NEAR(law.compute(input(&far, 20.0, 0.0, 0.0, Mode::kStandby)).swa_cmd_rad, ref_far, 1e-12);
}

TEST(LqrLaw, NoCentreNoReference) {
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), plain_params(), constant_table(kK)), ConfigureStatus::kOk);
  const LawReference r = law.compute(input(nullptr, 20.0, 0.0, 0.1, Mode::kActive));
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(r.finite);
}

TEST(LqrLaw, ConfigureRefusesAnEmptyTableAndOneForAnotherPeriod) {
  LqrLaw law;
  const ControllerParams p = plain_params();
  EXPECT_EQ(law.configure(mkz(), p, GainTable{}), ConfigureStatus::kBadGainTable);
  EXPECT_EQ(law.configure(mkz(), p, constant_table(kK, 0.02)), ConfigureStatus::kPeriodMismatch);
  EXPECT_EQ(law.configure(mkz(), p, constant_table(kK, 0.0)), ConfigureStatus::kPeriodMismatch) << "no period";
  GainTable t = constant_table(kK);
  t.set_identity({0, std::nan("")});
  EXPECT_EQ(law.configure(mkz(), p, t), ConfigureStatus::kPeriodMismatch);
  EXPECT_EQ(law.configure(mkz(), p, constant_table(kK, 0.01)), ConfigureStatus::kOk);
}

}  // namespace
}  // namespace latctl::core
