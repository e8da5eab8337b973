// Run metrics and the limit audit on hand-made traces whose numbers are worked out here, and the ISO 11270 limit
// model against the closed form with the vehicles' literal parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "latctl/core/types.hpp"
#include "latctl/sim/metrics.hpp"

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

core::VehicleParams rajamani() {
  core::VehicleParams p;
  p.mass_kg = 1573.0;
  p.yaw_inertia_kgm2 = 2873.0;
  p.lf_m = 1.1;
  p.lr_m = 1.58;
  p.cf_axle_n_per_rad = 160000.0;
  p.cr_axle_n_per_rad = 160000.0;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 500.0 * kPi / 180.0;
  p.max_swa_rate_rad_s = 400.0 * kPi / 180.0;
  return p;
}

TEST(LimitModel, MkzAt20MpsIsTheNeutralSteerClosedForm) {
  const LimitModel m{mkz(), 3.0, 5.0};
  // Kv = 0 for the MKZ (lf = lr, Cf = Cr): angle = ratio * L * a / v^2, rate = ratio * L * j / v^2.
  EXPECT_NEAR(m.angle_deg(20.0), 16.0 * 2.8448 * 3.0 / 400.0 * 180.0 / kPi, 1e-9);   // 19.56 deg
  EXPECT_NEAR(m.rate_deg_s(20.0), 16.0 * 2.8448 * 5.0 / 400.0 * 180.0 / kPi, 1e-9);  // 32.60 deg/s
  EXPECT_NEAR(m.angle_deg(20.0), 19.56, 0.005);
}

TEST(LimitModel, UndersteerRaisesTheLimitAndTheActuatorCapsIt) {
  const LimitModel m{rajamani(), 3.0, 5.0};
  // Kv = (lr - lf) m / (C L) for equal axle stiffness = 0.48 * 1573 / (160000 * 2.68).
  const double kv = 0.48 * 1573.0 / (160000.0 * 2.68);
  const double v = 25.0;
  EXPECT_NEAR(m.angle_deg(v), 16.0 * (2.68 + kv * v * v) * 3.0 / (v * v) * 180.0 / kPi, 1e-9);
  // At 2 m/s the ISO angle (16 * 2.68 * 0.75 rad) is far beyond the 500 deg end stop.
  EXPECT_DOUBLE_EQ(m.angle_deg(2.0), 500.0);
  // The rate there is the front axle's direct jerk bound, ratio m j / Cf = 16 * 1573 * 5 / 160000 rad/s.
  EXPECT_NEAR(m.rate_deg_s(2.0), 16.0 * 1573.0 * 5.0 / 160000.0 * 180.0 / kPi, 1e-9);
  EXPECT_DOUBLE_EQ(m.angle_deg(0.0), 500.0);  // below 0.1 m/s: actuator only
}

TraceRow row(double t, double e, double cmd = 0.0, bool req = false, double speed = 20.0) {
  TraceRow r;
  r.t_s = t;
  r.e_lat_true_m = e;
  r.swa_cmd_deg = cmd;
  r.steer_request = req;
  r.speed_bus_mps = speed;
  r.s_m = 20.0 * t;
  r.mode = req ? core::Mode::kActive : core::Mode::kStandby;
  return r;
}

TEST(Summarize, SettleTimeOvershootRmsByHand) {
  const std::vector<double> e{0.5, 0.3, 0.1, -0.06, -0.02, 0.04, 0.01, 0.0};
  std::vector<TraceRow> rows;
  for (std::size_t i = 0; i < e.size(); ++i) rows.push_back(row(0.01 * static_cast<double>(i), e[i]));
  MetricsSpec spec;
  spec.initial_offset_m = 0.5;
  const Summary s = summarize(rows, spec, LimitModel{mkz(), 3.0, 5.0});
  EXPECT_DOUBLE_EQ(s.max_abs_lateral_error_m, 0.5);
  // Last sample outside the 0.05 m band is -0.06 at t = 0.03; settled from the next sample on.
  ASSERT_TRUE(s.settle_time_s.has_value());
  EXPECT_DOUBLE_EQ(*s.settle_time_s, 0.04);
  ASSERT_TRUE(s.overshoot_m.has_value());
  EXPECT_DOUBLE_EQ(*s.overshoot_m, 0.06);
  double sq = 0.0;
  for (double x : e) sq += x * x;
  EXPECT_NEAR(s.rms_lateral_error_m, std::sqrt(sq / 8.0), 1e-15);
  EXPECT_DOUBLE_EQ(s.final_abs_lateral_error_m, 0.0);
  EXPECT_FALSE(s.steady_state_lateral_error_m.has_value());  // no window in the spec
}

TEST(Summarize, NotSettledAndNoOvershootWhenStartingInsideTheBand) {
  std::vector<TraceRow> rows{row(0.0, 0.0), row(0.01, 0.02), row(0.02, 0.07)};
  MetricsSpec spec;  // initial offset 0: inside the band
  const Summary s = summarize(rows, spec, LimitModel{mkz(), 3.0, 5.0});
  EXPECT_FALSE(s.settle_time_s.has_value());  // outside the band at the end
  EXPECT_FALSE(s.overshoot_m.has_value());
  rows.pop_back();
  const Summary s2 = summarize(rows, spec, LimitModel{mkz(), 3.0, 5.0});
  ASSERT_TRUE(s2.settle_time_s.has_value());
  EXPECT_DOUBLE_EQ(*s2.settle_time_s, 0.0);  // never left the band
}

TEST(Summarize, SteadyStateWindowByArcLength) {
  std::vector<TraceRow> rows;
  for (int i = 0; i < 100; ++i) rows.push_back(row(0.01 * i, i < 50 ? 0.3 : (i % 2 ? 0.012 : 0.004)));
  MetricsSpec spec;
  spec.has_steady_window = true;
  spec.steady_from_s_m = 10.0;  // s = 20 t: t >= 0.5 s, i >= 50
  spec.steady_to_s_m = 100.0;
  const Summary s = summarize(rows, spec, LimitModel{mkz(), 3.0, 5.0});
  ASSERT_TRUE(s.steady_state_lateral_error_m.has_value());
  EXPECT_DOUBLE_EQ(*s.steady_state_lateral_error_m, 0.012);
  EXPECT_NEAR(*s.steady_state_mean_lateral_error_m, 0.008, 1e-15);
}

TEST(Summarize, AccelJerkRateAndHeadingMaxima) {
  std::vector<TraceRow> rows{row(0.0, 0.0), row(0.01, 0.0), row(0.02, 0.0)};
  rows[1].a_y_mps2 = -2.5;
  rows[2].a_y_mps2 = -2.45;
  rows[1].e_heading_true_rad = -0.03;
  rows[2].swa_rate_deg_s = 40.0;
  fill_jerk(nullptr, rows[0]);
  fill_jerk(&rows[0], rows[1]);
  fill_jerk(&rows[1], rows[2]);
  EXPECT_NEAR(rows[1].jerk_y_mps3, -250.0, 1e-9);
  const Summary s = summarize(rows, MetricsSpec{}, LimitModel{mkz(), 3.0, 5.0});
  EXPECT_DOUBLE_EQ(s.max_lateral_accel_mps2, 2.5);
  EXPECT_NEAR(s.max_lateral_jerk_mps3, 250.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.max_abs_heading_error_rad, 0.03);
  EXPECT_DOUBLE_EQ(s.max_swa_rate_deg_s, 40.0);
}

TEST(LimitAudit, AngleBoundWithHalfAStepOfRounding) {
  // Limit at 20 m/s: 19.5624 deg; a command may read up to 0.05 deg beyond it after 0.1 deg rounding.
  const LimitModel m{mkz(), 3.0, 5.0};
  const std::vector<TraceRow> ok{row(0.0, 0.0, 19.6, false), row(0.01, 0.0, -19.6, false)};
  EXPECT_EQ(summarize(ok, MetricsSpec{}, m).angle_violations, 0u);
  const std::vector<TraceRow> bad{row(0.0, 0.0, 19.7, false), row(0.01, 0.0, -19.7, true), row(0.02, 0.0, 0.0)};
  const Summary s = summarize(bad, MetricsSpec{}, m);
  EXPECT_EQ(s.angle_violations, 2u);
  EXPECT_EQ(s.limit_violations, 2u);
}

TEST(LimitAudit, RateBoundWhileSteeringAndBumplessEngage) {
  // Rate limit at 20 m/s: 32.60 deg/s -> 0.326 deg per 10 ms, plus one 0.1 deg step of rounding: 0.426.
  const LimitModel m{mkz(), 3.0, 5.0};
  std::vector<TraceRow> rows{row(0.0, 0.0, 5.0, false), row(0.01, 0.0, 5.3, true),  row(0.02, 0.0, 5.7, true),
                             row(0.03, 0.0, 6.2, true), row(0.04, 0.0, 6.0, false), row(0.05, 0.0, 0.0, false)};
  for (auto& r : rows) r.swa_meas_bus_deg = 5.0;
  const Summary s = summarize(rows, MetricsSpec{}, m);
  EXPECT_EQ(s.rate_violations, 1u);  // 5.7 -> 6.2 (0.5 deg); 5.3 -> 5.7 (0.4) is within 0.426
  EXPECT_EQ(s.command_jumps, 1u);    // the same cycle; the engage at 5.3 from 5.0 measured is bumpless
  EXPECT_NEAR(s.max_command_step_deg, 0.5, 1e-12);
  // The drop of the request bit (6.2 -> 6.0 -> 0.0) is not steering: the EPS no longer follows.

  std::vector<TraceRow> jump{row(0.0, 0.0, 0.0, false), row(0.01, 0.0, 3.0, true)};
  jump[1].swa_meas_bus_deg = 0.0;  // engaged 3 deg away from the wheel
  const Summary sj = summarize(jump, MetricsSpec{}, m);
  EXPECT_EQ(sj.command_jumps, 1u);
  EXPECT_EQ(sj.rate_violations, 0u);
}

TEST(Summarize, ModeTransitionsAndSequence) {
  std::vector<TraceRow> rows;
  const core::Mode modes[] = {core::Mode::kOff,     core::Mode::kStandby, core::Mode::kStandby, core::Mode::kActive,
                              core::Mode::kRampOut, core::Mode::kStandby, core::Mode::kActive};
  for (int i = 0; i < 7; ++i) {
    rows.push_back(row(0.01 * i, 0.0));
    rows.back().mode = modes[i];
  }
  const Summary s = summarize(rows, MetricsSpec{}, LimitModel{mkz(), 3.0, 5.0});
  ASSERT_EQ(s.mode_transitions.size(), 6u);
  EXPECT_DOUBLE_EQ(s.mode_transitions[2].t_s, 0.03);
  EXPECT_EQ(s.mode_transitions[2].mode, core::Mode::kActive);
  const std::vector<core::Mode> want{core::Mode::kOff,     core::Mode::kStandby, core::Mode::kActive,
                                     core::Mode::kRampOut, core::Mode::kStandby, core::Mode::kActive};
  EXPECT_EQ(mode_sequence(s), want);
  EXPECT_NEAR(s.active_fraction, 2.0 / 7.0, 1e-15);
}

}  // namespace
}  // namespace latctl::sim
