// Input plausibility: every garbage value is rejected with its fault bit; good values pass unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "latctl/core/input_validation.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

VehicleParams vehicle() {
  VehicleParams v;
  v.mass_kg = 2080.0;
  v.yaw_inertia_kgm2 = 4208.0;
  v.lf_m = 1.4224;
  v.lr_m = 1.4224;
  v.cf_axle_n_per_rad = 155494.663;
  v.cr_axle_n_per_rad = 155494.663;
  v.steering_ratio = 16.0;
  v.max_swa_rad = 470.0 * kRadPerDeg;
  v.max_swa_rate_rad_s = 490.0 * kRadPerDeg;
  return v;
}

LaneLineInput good_line(double c0) {
  LaneLineInput l;
  l.c0_m = c0;
  l.c1_rad = 0.01;
  l.c2_per_m = 1e-4;
  l.c3_per_m2 = 1e-6;
  l.quality = 3;
  l.view_range_m = 60.0;
  l.arrival_time_s = 9.95;
  l.health = Health::kFresh;
  return l;
}

Inputs good() {
  Inputs in;
  in.time_s = 10.0;
  in.speed_mps = 20.0;
  in.speed_health = Health::kFresh;
  in.yaw_rate_rad_s = 0.01;
  in.yaw_rate_health = Health::kFresh;
  in.left_lane = good_line(1.8);
  in.right_lane = good_line(-1.8);
  in.swa_meas_deg = 12.0;
  in.swa_rate_meas_deg_s = -3.0;
  in.driver_torque_nm = 0.4;
  in.eps_state = EpsState::kReady;
  in.eps_health = Health::kFresh;
  in.lka_request = true;
  in.request_health = Health::kFresh;
  return in;
}

// Frames taken as current on arrival unless a test says otherwise.
ControllerParams no_latency() {
  ControllerParams p;
  p.camera_latency_s = 0.0;
  return p;
}
const ControllerParams kParams = no_latency();

TEST(InputValidation, GoodInputsPassUnchanged) {
  const CheckedInputs c = check_inputs(good(), vehicle(), kParams);
  EXPECT_EQ(c.fault_bits, 0);
  EXPECT_TRUE(c.speed_ok);
  EXPECT_EQ(c.speed_mps, 20.0);
  EXPECT_TRUE(c.yaw_rate_ok);
  EXPECT_EQ(c.yaw_rate_rad_s, 0.01);
  EXPECT_TRUE(c.eps_ok);
  EXPECT_DOUBLE_EQ(c.swa_meas_rad, 12.0 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(c.swa_rate_rad_s, -3.0 * kRadPerDeg);
  EXPECT_EQ(c.driver_torque_nm, 0.4);
  EXPECT_EQ(c.eps_state, EpsState::kReady);
  EXPECT_TRUE(c.request_on);
  EXPECT_TRUE(c.left.ok);
  EXPECT_TRUE(c.right.ok);
  EXPECT_EQ(c.left.poly.c0, 1.8);
  EXPECT_EQ(c.right.poly.c3, 1e-6);
  EXPECT_EQ(c.left.exposure_time_s, 9.95);
  EXPECT_FALSE(c.e2e_failure);
}

TEST(InputValidation, SpeedRejections) {
  for (double v : {kNan, kInf, -kInf, -0.1, 100.5, 1e300}) {
    Inputs in = good();
    in.speed_mps = v;
    const CheckedInputs c = check_inputs(in, vehicle(), kParams);
    EXPECT_FALSE(c.speed_ok) << v;
    EXPECT_EQ(c.speed_mps, 0.0) << "a rejected value never comes out";
    EXPECT_EQ(c.fault_bits, fault_bit::speed_invalid) << v;
  }
  for (Health h : {Health::kStale, Health::kInvalid, static_cast<Health>(9)}) {
    Inputs in = good();
    in.speed_health = h;
    EXPECT_FALSE(check_inputs(in, vehicle(), kParams).speed_ok);
  }
  Inputs zero = good();
  zero.speed_mps = 0.0;
  EXPECT_TRUE(check_inputs(zero, vehicle(), kParams).speed_ok);
}

TEST(InputValidation, YawRateRejections) {
  for (double r : {kNan, kInf, 2.5, -2.5}) {
    Inputs in = good();
    in.yaw_rate_rad_s = r;
    const CheckedInputs c = check_inputs(in, vehicle(), kParams);
    EXPECT_FALSE(c.yaw_rate_ok) << r;
    EXPECT_EQ(c.fault_bits, fault_bit::yaw_rate_invalid);
  }
  Inputs stale = good();
  stale.yaw_rate_health = Health::kStale;
  EXPECT_FALSE(check_inputs(stale, vehicle(), kParams).yaw_rate_ok);
}

TEST(InputValidation, AnyBadEpsValueRejectsTheWholeMessage) {
  auto expect_rejected = [](const Inputs& in, const char* what) {
    const CheckedInputs c = check_inputs(in, vehicle(), kParams);
    EXPECT_FALSE(c.eps_ok) << what;
    EXPECT_EQ(c.fault_bits & fault_bit::eps_invalid, fault_bit::eps_invalid) << what;
    EXPECT_EQ(c.swa_meas_rad, 0.0) << what;
  };
  Inputs in = good();
  in.swa_meas_deg = kNan;
  expect_rejected(in, "angle nan");
  in = good();
  in.swa_meas_deg = 491.0;  // 470 + 20 margin
  expect_rejected(in, "angle beyond the wheel's travel");
  in = good();
  in.swa_rate_meas_deg_s = -kInf;
  expect_rejected(in, "rate inf");
  in = good();
  in.swa_rate_meas_deg_s = 2500.0;
  expect_rejected(in, "rate absurd");
  in = good();
  in.driver_torque_nm = 60.0;
  expect_rejected(in, "torque absurd");
  in = good();
  in.eps_state = static_cast<EpsState>(7);
  expect_rejected(in, "state unknown");
  in = good();
  in.eps_health = Health::kStale;
  expect_rejected(in, "stale");
  in = good();
  in.swa_meas_deg = 489.0;
  EXPECT_TRUE(check_inputs(in, vehicle(), kParams).eps_ok);
}

TEST(InputValidation, EpsFaultStateIsUsableButFlagged) {
  Inputs in = good();
  in.eps_state = EpsState::kFault;
  const CheckedInputs c = check_inputs(in, vehicle(), kParams);
  EXPECT_TRUE(c.eps_ok);
  EXPECT_EQ(c.eps_state, EpsState::kFault);
  EXPECT_EQ(c.fault_bits, fault_bit::eps_fault);
}

TEST(InputValidation, RequestCountsAsOffUnlessFresh) {
  Inputs in = good();
  in.request_health = Health::kStale;
  CheckedInputs c = check_inputs(in, vehicle(), kParams);
  EXPECT_FALSE(c.request_on);
  EXPECT_EQ(c.fault_bits, fault_bit::request_invalid);
  in = good();
  in.lka_request = false;
  c = check_inputs(in, vehicle(), kParams);
  EXPECT_FALSE(c.request_on);
  EXPECT_EQ(c.fault_bits, 0);
}

TEST(InputValidation, CameraLatencyDatesEachLaneFrameBackToWhenItWasTaken) {
  // A frame that arrived at t = 9.95 s from a camera 60 ms late was taken at 9.89 s; age is still judged on arrival.
  ControllerParams p;
  p.camera_latency_s = 0.06;
  Inputs in = good();
  in.left_lane.arrival_time_s = 9.95;
  in.right_lane.arrival_time_s = 9.95;
  const CheckedInputs c = check_inputs(in, vehicle(), p);
  ASSERT_TRUE(c.left.ok);
  ASSERT_TRUE(c.right.ok);
  EXPECT_NEAR(c.left.exposure_time_s, 9.89, 1e-12);
  EXPECT_NEAR(c.right.exposure_time_s, 9.89, 1e-12);
  in.left_lane.arrival_time_s = 10.0 - 0.29;  // 0.29 s after arrival: still within the 0.3 s age limit
  EXPECT_TRUE(check_inputs(in, vehicle(), p).left.ok);
}

TEST(InputValidation, LaneLineRejections) {
  constexpr double t = 10.0;
  EXPECT_TRUE(lane_line_usable(good_line(1.8), t, kParams));
  auto rejected = [&](auto mutate, const char* what) {
    LaneLineInput l = good_line(1.8);
    mutate(l);
    EXPECT_FALSE(lane_line_usable(l, t, kParams)) << what;
  };
  rejected([](LaneLineInput& l) { l.c0_m = 10.5; }, "|c0| > 10 m");
  rejected([](LaneLineInput& l) { l.c0_m = kNan; }, "c0 nan");
  rejected([](LaneLineInput& l) { l.c1_rad = 1.5; }, "c1");
  rejected([](LaneLineInput& l) { l.c2_per_m = -0.2; }, "c2");
  rejected([](LaneLineInput& l) { l.c3_per_m2 = kInf; }, "c3");
  rejected([](LaneLineInput& l) { l.quality = 1; }, "quality below minimum");
  rejected([](LaneLineInput& l) { l.quality = 4; }, "quality out of range");
  rejected([](LaneLineInput& l) { l.view_range_m = 5.0; }, "view range short");
  rejected([](LaneLineInput& l) { l.view_range_m = kNan; }, "view range nan");
  rejected([](LaneLineInput& l) { l.arrival_time_s = t - 0.31; }, "frame too old");
  rejected([](LaneLineInput& l) { l.arrival_time_s = t + 0.02; }, "frame from the future");
  rejected([](LaneLineInput& l) { l.arrival_time_s = kNan; }, "frame time nan");
  rejected([](LaneLineInput& l) { l.health = Health::kStale; }, "stale");
  rejected([](LaneLineInput& l) { l.health = static_cast<Health>(200); }, "health garbage");
  EXPECT_FALSE(lane_line_usable(good_line(1.8), kNan, kParams)) << "no time, no age";
  LaneLineInput edge = good_line(1.8);
  edge.arrival_time_s = t - 0.29;
  edge.quality = 2;
  edge.view_range_m = 10.0;
  EXPECT_TRUE(lane_line_usable(edge, t, kParams));
}

TEST(InputValidation, E2eFailureFlagsAndRemovesThatLane) {
  Inputs in = good();
  in.e2e.lane_left = true;
  const CheckedInputs c = check_inputs(in, vehicle(), kParams);
  EXPECT_TRUE(c.e2e_failure);
  EXPECT_FALSE(c.left.ok);
  EXPECT_TRUE(c.right.ok);
  EXPECT_EQ(c.fault_bits, fault_bit::e2e_failure);
  for (int g = 0; g < 5; ++g) {
    Inputs x = good();
    bool* flags[] = {&x.e2e.vehicle_dynamics, &x.e2e.eps_status, &x.e2e.lka_request, &x.e2e.lane_left,
                     &x.e2e.lane_right};
    *flags[g] = true;
    EXPECT_TRUE(check_inputs(x, vehicle(), kParams).e2e_failure) << g;
  }
}

}  // namespace
}  // namespace latctl::core
