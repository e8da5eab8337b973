// The controller's side of the law seam (lateral_law.hpp), with a law that records its calls and commands what
// the test tells it: the call order and what each call is given, that the shared stages (limits, limiter,
// supervisor, validation of the configuration) hold whatever the law does, and that latctl's LQR law handed in
// from outside gives exactly the outputs of the controller's own.
#include <gtest/gtest.h>

#include <cmath>

#include "controller_test_support.hpp"
#include "latctl/core/controller.hpp"

namespace latctl::core {
namespace {

using testing::constant_table;
using testing::mkz;
using testing::straight_inputs;

constexpr double kDt = 0.01;

class RecordingLaw final : public LateralLaw {
 public:
  double command_rad = 0.0;
  bool valid = true;
  bool finite = true;

  int resets = 0;
  int computes = 0;
  int feedbacks = 0;
  bool order_ok = true;  // compute, after_limit, compute, after_limit, ...
  LawInput last_in{};
  LawFeedback last_fb{};

  void reset() noexcept override { ++resets; }
  LawReference compute(const LawInput& in) noexcept override {
    order_ok = order_ok && computes == feedbacks;
    ++computes;
    last_in = in;
    return LawReference{valid, finite, command_rad};
  }
  void after_limit(const LawFeedback& fb, Diagnostics& d) noexcept override {
    order_ok = order_ok && computes == feedbacks + 1;
    ++feedbacks;
    last_fb = fb;
    d.e_d_m = 42.0;  // the law's own diagnostics reach the outputs
  }
};

ControllerParams params() {
  ControllerParams p;
  p.camera_latency_s = 0.0;  // hand-made frames
  return p;
}

TEST(LawSeam, ConfigureChecksTheSharedPartsForEveryLaw) {
  Controller c;
  RecordingLaw law;
  VehicleParams v = mkz();
  v.mass_kg = -1.0;
  EXPECT_EQ(c.configure(v, params(), law), ConfigureStatus::kBadVehicle);
  ControllerParams p = params();
  p.max_dt_s = 0.0;
  EXPECT_EQ(c.configure(mkz(), p, law), ConfigureStatus::kBadParams);
  // The oversteer check is the limits', so it holds for every law (the baselines' copy of the pipeline lacked it).
  v = mkz();
  v.cr_axle_n_per_rad = 40000.0;
  EXPECT_EQ(c.configure(v, params(), law), ConfigureStatus::kOversteerLimit);
  EXPECT_FALSE(c.configured());
  EXPECT_EQ(law.resets, 0);
  ASSERT_EQ(c.configure(mkz(), params(), law), ConfigureStatus::kOk);
  EXPECT_EQ(law.resets, 1);
  EXPECT_EQ(&c.law(), &law);
  c.reset();
  EXPECT_EQ(law.resets, 2);
}

TEST(LawSeam, EachCycleComputesThenLearnsWhatTheLimiterDid) {
  Controller c;
  RecordingLaw law;
  law.command_rad = 3.0;  // far beyond the angle limit at 20 m/s (19.6 deg = 0.34 rad)
  ASSERT_EQ(c.configure(mkz(), params(), law), ConfigureStatus::kOk);
  Outputs out;
  Mode previous = Mode::kOff;
  double swa_deg = 0.0;
  double t = 10.0;
  double previous_cmd_deg = 0.0;
  bool was_requesting = false;
  int limited_cycles = 0;
  for (int k = 0; k < 200; ++k, t += kDt) {
    Inputs in = straight_inputs(t, 20.0, 0.0, swa_deg);
    in.lka_request = k < 150;
    c.step(in, out);
    ASSERT_EQ(law.computes, k + 1);
    ASSERT_EQ(law.feedbacks, k + 1);
    EXPECT_EQ(law.last_in.previous_mode, previous) << k;
    EXPECT_EQ(law.last_fb.mode, out.mode) << k;
    EXPECT_EQ(law.last_fb.sent, out.steer_request) << k;
    EXPECT_NEAR(law.last_in.speed_mps, 20.0, 1e-12);
    EXPECT_NE(law.last_in.centre, nullptr);
    EXPECT_EQ(out.diag.e_d_m, 42.0);
    if (out.steer_request) {
      EXPECT_NEAR(law.last_fb.limited.swa_rad * 180.0 / kPi, out.swa_cmd_deg, 1e-9) << k;
      // The limits are the controller's, whatever the law asks: angle, and rate against the last command sent.
      EXPECT_LE(std::fabs(out.swa_cmd_deg), out.diag.swa_limit_deg + 1e-9) << k;
      if (was_requesting) {
        EXPECT_LE(std::fabs(out.swa_cmd_deg - previous_cmd_deg), out.diag.swa_rate_limit_deg_s * kDt + 1e-9) << k;
      }
      if (out.mode == Mode::kActive) {
        EXPECT_EQ(law.last_fb.u_rad, 3.0);
        limited_cycles += (out.fault_bits & fault_bit::limit_active) != 0;
      }
      swa_deg = out.swa_cmd_deg;
    }
    previous = out.mode;
    previous_cmd_deg = out.swa_cmd_deg;
    was_requesting = out.steer_request;
  }
  EXPECT_TRUE(law.order_ok);
  EXPECT_GT(limited_cycles, 100);
  EXPECT_NE(out.mode, Mode::kActive);  // the switch went off at cycle 150
}

TEST(LawSeam, TheLawsValidityGatesEngagementAndANonFiniteLawFaults) {
  Controller c;
  RecordingLaw law;
  law.valid = false;
  ASSERT_EQ(c.configure(mkz(), params(), law), ConfigureStatus::kOk);
  Outputs out;
  double t = 10.0;
  for (int k = 0; k < 20; ++k, t += kDt) c.step(straight_inputs(t, 20.0, 0.0, 0.0), out);
  EXPECT_EQ(out.mode, Mode::kStandby);
  EXPECT_FALSE(out.diag.target_valid);
  law.valid = true;
  c.step(straight_inputs(t, 20.0, 0.0, 0.0), out);
  t += kDt;
  EXPECT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(out.diag.target_valid);
  law.finite = false;
  c.step(straight_inputs(t, 20.0, 0.0, 0.0), out);
  EXPECT_EQ(out.mode, Mode::kFault);
  EXPECT_NE(out.fault_bits & fault_bit::internal_non_finite, 0);
  EXPECT_FALSE(out.steer_request);
}

TEST(LawSeam, TheLawGetsNoCentreOnceTheHoldHasExpired) {
  Controller c;
  RecordingLaw law;
  ASSERT_EQ(c.configure(mkz(), params(), law), ConfigureStatus::kOk);
  Outputs out;
  double t = 10.0;
  for (int k = 0; k < 5; ++k, t += kDt) c.step(straight_inputs(t, 20.0, 0.0, 0.0), out);
  EXPECT_NE(law.last_in.centre, nullptr);
  Inputs lost = straight_inputs(t, 20.0, 0.0, 0.0);
  lost.left_lane.health = Health::kInvalid;
  lost.right_lane.health = Health::kInvalid;
  const int hold_cycles = static_cast<int>(ControllerParams{}.lane_hold_time_s / kDt);
  for (int k = 0; k < hold_cycles - 2; ++k, t += kDt) {
    lost.time_s = t;
    c.step(lost, out);
    ASSERT_NE(law.last_in.centre, nullptr) << "held centre, cycle " << k;
  }
  for (int k = 0; k < 5; ++k, t += kDt) {
    lost.time_s = t;
    c.step(lost, out);
  }
  EXPECT_EQ(law.last_in.centre, nullptr);
}

TEST(LawSeam, TheLqrLawHandedInGivesTheOutputsOfTheControllersOwn) {
  const ControllerParams p = params();
  const GainTable table = constant_table();
  Controller own;
  ASSERT_EQ(own.configure(mkz(), p, table), ConfigureStatus::kOk);
  LqrLaw law;
  ASSERT_EQ(law.configure(mkz(), p, table), ConfigureStatus::kOk);
  Controller handed;
  ASSERT_EQ(handed.configure(mkz(), p, law), ConfigureStatus::kOk);
  Outputs a;
  Outputs b;
  double t = 10.0;
  double swa = 0.0;
  for (int k = 0; k < 600; ++k, t += kDt) {
    Inputs in = straight_inputs(t, 15.0 + 0.01 * k, 0.4 * std::sin(0.02 * k), swa);
    in.lka_request = (k / 150) % 2 == 0;
    own.step(in, a);
    handed.step(in, b);
    ASSERT_EQ(a.swa_cmd_deg, b.swa_cmd_deg) << k;
    ASSERT_EQ(a.mode, b.mode) << k;
    ASSERT_EQ(a.fault_bits, b.fault_bits) << k;
    ASSERT_EQ(a.diag.delta_int_rad, b.diag.delta_int_rad) << k;
    if (a.steer_request) swa = a.swa_cmd_deg;
  }
}

}  // namespace
}  // namespace latctl::core
