// The supervisor's transition table, edge by edge (docs/controller.md has the same table).
#include <gtest/gtest.h>

#include "latctl/core/supervisor.hpp"

namespace latctl::core {
namespace {

constexpr double kDt = 0.01;

// Everything an engage needs.
SupervisorInputs all_ok() {
  SupervisorInputs s;
  s.request_on = true;
  s.fault = false;
  s.signals_ok = true;
  s.speed_in_range = true;
  s.eps_ready = true;
  s.lane_available = true;
  s.lane_hold_expired = false;
  s.target_valid = true;
  s.driver_torque_high = false;
  s.swa_within_limit = true;
  s.ramp_agrees = false;
  s.dt_s = kDt;
  return s;
}

class SupervisorTest : public ::testing::Test {
 protected:
  void SetUp() override { sup.configure(params); }

  void to_standby() {
    SupervisorInputs s = all_ok();
    ASSERT_EQ(sup.step(s), Mode::kStandby);
  }
  void to_active() {
    to_standby();
    ASSERT_EQ(sup.step(all_ok()), Mode::kActive);
  }
  void to_ramp_out() {
    to_active();
    SupervisorInputs s = all_ok();
    s.request_on = false;
    ASSERT_EQ(sup.step(s), Mode::kRampOut);
  }
  void to_fault() {
    SupervisorInputs s = all_ok();
    s.fault = true;
    ASSERT_EQ(sup.step(s), Mode::kFault);
  }

  ControllerParams params{};
  Supervisor sup;
};

TEST_F(SupervisorTest, StartsOff) { EXPECT_EQ(sup.mode(), Mode::kOff); }

TEST_F(SupervisorTest, OffStaysOffWithoutRequest) {
  SupervisorInputs s = all_ok();
  s.request_on = false;
  EXPECT_EQ(sup.step(s), Mode::kOff);
}

TEST_F(SupervisorTest, OffToStandbyOnRequest) { to_standby(); }

TEST_F(SupervisorTest, OffToFault) { to_fault(); }

TEST_F(SupervisorTest, StandbyToOffWhenRequestGoes) {
  to_standby();
  SupervisorInputs s = all_ok();
  s.request_on = false;
  EXPECT_EQ(sup.step(s), Mode::kOff);
}

TEST_F(SupervisorTest, StandbyToActiveWhenEverythingHoldsAndSaysEngaged) {
  to_standby();
  EXPECT_EQ(sup.step(all_ok()), Mode::kActive);
  EXPECT_TRUE(sup.engaged());
  EXPECT_EQ(sup.step(all_ok()), Mode::kActive);
  EXPECT_FALSE(sup.engaged()) << "engaged() marks only the first ACTIVE cycle";
}

TEST_F(SupervisorTest, StandbyStaysWhenAnyEngageConditionIsMissing) {
  using Field = bool SupervisorInputs::*;
  struct Case {
    Field field;
    bool bad_value;
    const char* name;
  };
  const Case cases[] = {
      {&SupervisorInputs::signals_ok, false, "signals"},
      {&SupervisorInputs::speed_in_range, false, "speed range"},
      {&SupervisorInputs::eps_ready, false, "eps ready"},
      {&SupervisorInputs::lane_available, false, "lane (a held centre is not enough to engage)"},
      {&SupervisorInputs::target_valid, false, "target"},
      {&SupervisorInputs::driver_torque_high, true, "driver torque"},
      {&SupervisorInputs::swa_within_limit, false, "wheel beyond the angle limit"},
  };
  for (const Case& c : cases) {
    sup.reset();
    to_standby();
    SupervisorInputs s = all_ok();
    s.*(c.field) = c.bad_value;
    EXPECT_EQ(sup.step(s), Mode::kStandby) << c.name;
  }
}

TEST_F(SupervisorTest, StandbyToFault) {
  to_standby();
  to_fault();
}

TEST_F(SupervisorTest, ActiveToRampOutOnEachLossOfCondition) {
  using Field = bool SupervisorInputs::*;
  struct Case {
    Field field;
    bool bad_value;
    const char* name;
  };
  const Case cases[] = {
      {&SupervisorInputs::request_on, false, "request off"},
      {&SupervisorInputs::signals_ok, false, "stale/invalid speed, yaw rate, EPS or time"},
      {&SupervisorInputs::speed_in_range, false, "speed out of range"},
      {&SupervisorInputs::eps_ready, false, "EPS not ready"},
      {&SupervisorInputs::target_valid, false, "no target"},
      {&SupervisorInputs::lane_hold_expired, true, "lane lost longer than the hold"},
  };
  for (const Case& c : cases) {
    sup.reset();
    to_active();
    SupervisorInputs s = all_ok();
    s.*(c.field) = c.bad_value;
    EXPECT_EQ(sup.step(s), Mode::kRampOut) << c.name;
  }
}

TEST_F(SupervisorTest, ActiveKeepsSteeringOnDeadReckoningWhileTheHoldRuns) {
  to_active();
  SupervisorInputs s = all_ok();
  s.lane_available = false;  // held centre still gives a target
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sup.step(s), Mode::kActive);
  s.lane_hold_expired = true;
  EXPECT_EQ(sup.step(s), Mode::kRampOut);
}

TEST_F(SupervisorTest, ActiveToRampOutOnlyAfterDriverTorqueLastedTheOverrideTime) {
  to_active();
  SupervisorInputs s = all_ok();
  s.driver_torque_high = true;
  // t_override = 0.2 s at 10 ms: the 20th cycle of torque reaches it.
  for (int i = 1; i < 20; ++i) {
    ASSERT_EQ(sup.step(s), Mode::kActive) << i;
    EXPECT_FALSE(sup.override_detected());
  }
  EXPECT_EQ(sup.step(s), Mode::kRampOut);
  EXPECT_TRUE(sup.override_detected());
}

TEST_F(SupervisorTest, ShortTorquePulsesDoNotAccumulate) {
  to_active();
  for (int k = 0; k < 10; ++k) {
    SupervisorInputs s = all_ok();
    s.driver_torque_high = true;
    for (int i = 0; i < 15; ++i) ASSERT_EQ(sup.step(s), Mode::kActive);
    ASSERT_EQ(sup.step(all_ok()), Mode::kActive);
  }
}

TEST_F(SupervisorTest, ActiveToFault) {
  to_active();
  to_fault();
}

TEST_F(SupervisorTest, RampOutToStandbyWhenCommandAndMeasuredAgree) {
  to_ramp_out();
  SupervisorInputs s = all_ok();
  EXPECT_EQ(sup.step(s), Mode::kRampOut);
  s.ramp_agrees = true;
  EXPECT_EQ(sup.step(s), Mode::kStandby);
}

TEST_F(SupervisorTest, RampOutToOffWhenAgreeingWithTheRequestOff) {
  to_ramp_out();
  SupervisorInputs s = all_ok();
  s.request_on = false;
  s.ramp_agrees = true;
  EXPECT_EQ(sup.step(s), Mode::kOff);
}

TEST_F(SupervisorTest, RampOutEndsAfterTheRampTimeEvenWithoutAgreement) {
  to_ramp_out();
  SupervisorInputs s = all_ok();
  s.request_on = false;
  // t_ramp = 1.0 s: 99 cycles of 10 ms stay, the 100th ends it (ramp time accumulates in binary, so allow one).
  int cycles = 0;
  while (sup.step(s) == Mode::kRampOut && cycles < 1000) ++cycles;
  EXPECT_GE(cycles, 99);
  EXPECT_LE(cycles, 100);
  EXPECT_EQ(sup.mode(), Mode::kOff);
}

TEST_F(SupervisorTest, RampOutEndsEvenIfTheClockStops) {
  to_ramp_out();
  SupervisorInputs s = all_ok();
  s.dt_s = 0.0;
  int cycles = 0;
  while (sup.step(s) == Mode::kRampOut && cycles < 10000) ++cycles;
  EXPECT_EQ(cycles, 199);  // 2 * t_ramp / period = 200 cycles
  EXPECT_EQ(sup.mode(), Mode::kStandby);
}

TEST_F(SupervisorTest, TheStalledClockCapFollowsTheRampTime) {
  params.ramp_out_time_s = 0.5;  // 2 x 0.5 s / 10 ms = 100 cycles
  sup.configure(params);
  to_ramp_out();
  SupervisorInputs s = all_ok();
  s.dt_s = 0.0;
  int cycles = 0;
  while (sup.step(s) == Mode::kRampOut && cycles < 10000) ++cycles;
  EXPECT_EQ(cycles, 99);
}

// Binary-exact times (dt 0.0625 s, ramp time and override time 0.25 s = 4 cycles): each condition holds on the
// cycle its time is reached, not one later, and a second ramp-out starts its clock from zero again.
TEST_F(SupervisorTest, RampOutAndOverrideTimesAreReachedOnTheirCycleAndRestartEachTime) {
  params.ramp_out_time_s = 0.25;
  params.driver_override_time_s = 0.25;
  sup.configure(params);
  SupervisorInputs s = all_ok();
  s.dt_s = 0.0625;
  for (int round = 0; round < 2; ++round) {
    s.lane_hold_expired = false;
    s.driver_torque_high = false;
    if (sup.mode() != Mode::kStandby) {
      ASSERT_EQ(sup.step(s), Mode::kStandby);
    }
    ASSERT_EQ(sup.step(s), Mode::kActive) << round;
    s.lane_hold_expired = true;  // leaves ACTIVE without a re-arm: back to STANDBY, then ACTIVE again
    ASSERT_EQ(sup.step(s), Mode::kRampOut) << round;
    int cycles = 0;
    while (sup.step(s) == Mode::kRampOut && cycles < 100) ++cycles;
    EXPECT_EQ(cycles, 3) << round;  // the 4th cycle reaches 0.25 s and ends it
    EXPECT_EQ(sup.mode(), Mode::kStandby) << round;
  }
  s.lane_hold_expired = false;
  ASSERT_EQ(sup.step(s), Mode::kActive);
  s.driver_torque_high = true;
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(sup.step(s), Mode::kActive) << k;
  EXPECT_EQ(sup.step(s), Mode::kRampOut);  // 4 x 0.0625 = 0.25 s of torque
  EXPECT_TRUE(sup.override_detected());
}

TEST_F(SupervisorTest, OnlyTheStepIntoActiveSaysEngaged) {
  EXPECT_FALSE(sup.engaged());
  EXPECT_FALSE(sup.override_detected());
  ASSERT_EQ(sup.step(all_ok()), Mode::kStandby);
  EXPECT_FALSE(sup.engaged());
  ASSERT_EQ(sup.step(all_ok()), Mode::kActive);
  EXPECT_TRUE(sup.engaged());
  ASSERT_EQ(sup.step(all_ok()), Mode::kActive);
  EXPECT_FALSE(sup.engaged());
  SupervisorInputs off = all_ok();
  off.request_on = false;
  ASSERT_EQ(sup.step(off), Mode::kRampOut);
  EXPECT_FALSE(sup.engaged());
  // enter_fault() after the decision: an engage decided in the same cycle is withdrawn.
  Supervisor other;
  other.configure(params);
  ASSERT_EQ(other.step(all_ok()), Mode::kStandby);
  ASSERT_EQ(other.step(all_ok()), Mode::kActive);
  ASSERT_TRUE(other.engaged());
  other.enter_fault();
  EXPECT_FALSE(other.engaged());
  EXPECT_EQ(other.mode(), Mode::kFault);
  // reset() forgets an engage and a detected override.
  other.reset();
  EXPECT_FALSE(other.engaged());
  EXPECT_FALSE(other.override_detected());
}

TEST_F(SupervisorTest, RampOutDoesNotReengageDirectly) {
  to_ramp_out();
  EXPECT_EQ(sup.step(all_ok()), Mode::kRampOut);
}

TEST_F(SupervisorTest, RampOutToFault) {
  to_ramp_out();
  to_fault();
}

TEST_F(SupervisorTest, FaultIsLatchedWhileTheRequestStaysOn) {
  to_active();
  to_fault();
  for (int i = 0; i < 100; ++i) EXPECT_EQ(sup.step(all_ok()), Mode::kFault);
}

TEST_F(SupervisorTest, FaultStaysWhileTheCauseIsPresentEvenWithTheRequestOff) {
  to_fault();
  SupervisorInputs s = all_ok();
  s.request_on = false;
  s.fault = true;
  EXPECT_EQ(sup.step(s), Mode::kFault);
}

TEST_F(SupervisorTest, FaultClearsOnlyThroughRequestOffThenOn) {
  to_active();
  to_fault();
  SupervisorInputs off = all_ok();
  off.request_on = false;
  EXPECT_EQ(sup.step(off), Mode::kOff);
  EXPECT_EQ(sup.step(all_ok()), Mode::kStandby);
  EXPECT_EQ(sup.step(all_ok()), Mode::kActive);
}

TEST_F(SupervisorTest, AbortToStandbyAndEnterFaultOverrideTheDecision) {
  to_active();
  sup.abort_to_standby();
  EXPECT_EQ(sup.mode(), Mode::kStandby);
  EXPECT_FALSE(sup.engaged());
  EXPECT_EQ(sup.step(all_ok()), Mode::kActive);
  sup.enter_fault();
  EXPECT_EQ(sup.mode(), Mode::kFault);
  EXPECT_EQ(sup.step(all_ok()), Mode::kFault);
}

}  // namespace
}  // namespace latctl::core

namespace latctl::core {
namespace {

class SupervisorRearm : public ::testing::Test {
 protected:
  void SetUp() override { sup.configure(params); }
  SupervisorInputs ok() {
    SupervisorInputs s;
    s.request_on = true;
    s.signals_ok = true;
    s.speed_in_range = true;
    s.eps_ready = true;
    s.lane_available = true;
    s.target_valid = true;
    s.driver_hands_light = true;
    s.swa_within_limit = true;
    s.ramp_agrees = true;  // RAMP_OUT ends at once
    s.dt_s = 0.01;
    return s;
  }
  ControllerParams params{};
  Supervisor sup;
};

TEST_F(SupervisorRearm, AfterLostDataTheSwitchMustBeSeenOffBeforeEngagingAgain) {
  ASSERT_EQ(sup.step(ok()), Mode::kStandby);
  ASSERT_EQ(sup.step(ok()), Mode::kActive);
  SupervisorInputs lost = ok();
  lost.signals_ok = false;  // e.g. VEHICLE_DYNAMICS timed out
  EXPECT_EQ(sup.step(lost), Mode::kRampOut);
  EXPECT_TRUE(sup.rearm_needed());
  EXPECT_EQ(sup.step(ok()), Mode::kStandby);
  // The data is back, for 100 cycles: no engagement of its own.
  for (int i = 0; i < 100; ++i) ASSERT_EQ(sup.step(ok()), Mode::kStandby) << i;
  SupervisorInputs off = ok();
  off.request_on = false;
  EXPECT_EQ(sup.step(off), Mode::kOff);
  EXPECT_FALSE(sup.rearm_needed());
  EXPECT_EQ(sup.step(ok()), Mode::kStandby);  // the rising edge
  EXPECT_EQ(sup.step(ok()), Mode::kActive);
}

TEST_F(SupervisorRearm, AnEpsThatStopsBeingReadyAlsoNeedsARisingEdge) {
  ASSERT_EQ(sup.step(ok()), Mode::kStandby);
  ASSERT_EQ(sup.step(ok()), Mode::kActive);
  SupervisorInputs eps = ok();
  eps.eps_ready = false;
  EXPECT_EQ(sup.step(eps), Mode::kRampOut);
  EXPECT_EQ(sup.step(ok()), Mode::kStandby);
  EXPECT_EQ(sup.step(ok()), Mode::kStandby);
}

// A silent LKA_REQUEST reads as off, but it is not the driver switching off: when the message comes back with the
// switch still on, that is no rising edge (panda keeps the last received state). Only an off read from a fresh
// frame re-arms, and only such an off clears a latched FAULT.
TEST_F(SupervisorRearm, AStaleRequestIsNotTheDriverSwitchingOff) {
  ASSERT_EQ(sup.step(ok()), Mode::kStandby);
  ASSERT_EQ(sup.step(ok()), Mode::kActive);
  SupervisorInputs stale = ok();
  stale.request_on = false;
  stale.request_stale = true;
  EXPECT_EQ(sup.step(stale), Mode::kRampOut);
  EXPECT_TRUE(sup.rearm_needed());
  EXPECT_EQ(sup.step(stale), Mode::kOff);
  for (int i = 0; i < 20; ++i) ASSERT_EQ(sup.step(stale), Mode::kOff) << i;
  EXPECT_TRUE(sup.rearm_needed());
  // The message is back, switch on: STANDBY, and no engagement of its own.
  for (int i = 0; i < 100; ++i) ASSERT_NE(sup.step(ok()), Mode::kActive) << i;
  SupervisorInputs off = ok();
  off.request_on = false;
  EXPECT_EQ(sup.step(off), Mode::kOff);
  EXPECT_FALSE(sup.rearm_needed());
  EXPECT_EQ(sup.step(ok()), Mode::kStandby);
  EXPECT_EQ(sup.step(ok()), Mode::kActive);
}

TEST_F(SupervisorRearm, OnlyAFreshOffClearsALatchedFault) {
  ASSERT_EQ(sup.step(ok()), Mode::kStandby);
  SupervisorInputs fault = ok();
  fault.fault = true;
  ASSERT_EQ(sup.step(fault), Mode::kFault);
  SupervisorInputs stale = ok();
  stale.request_on = false;
  stale.request_stale = true;
  for (int i = 0; i < 20; ++i) ASSERT_EQ(sup.step(stale), Mode::kFault) << i;
  SupervisorInputs off = ok();
  off.request_on = false;
  EXPECT_EQ(sup.step(off), Mode::kOff);
}

TEST_F(SupervisorRearm, LaneLossAndSpeedRangeResumeOnTheirOwn) {
  ASSERT_EQ(sup.step(ok()), Mode::kStandby);
  ASSERT_EQ(sup.step(ok()), Mode::kActive);
  SupervisorInputs slow = ok();
  slow.speed_in_range = false;
  EXPECT_EQ(sup.step(slow), Mode::kRampOut);
  EXPECT_FALSE(sup.rearm_needed());
  EXPECT_EQ(sup.step(ok()), Mode::kStandby);
  EXPECT_EQ(sup.step(ok()), Mode::kActive);
}

}  // namespace
}  // namespace latctl::core
