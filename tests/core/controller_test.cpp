// Controller::step end to end with hand-made inputs: configuration checks, bumpless engage, the passive command,
// lane loss with dead-reckoning hold, ramp-out, override, faults, time handling and the limit conflict.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "controller_test_support.hpp"
#include "latctl/core/controller.hpp"

namespace latctl::core {
namespace {

using testing::constant_table;
using testing::mkz;
using testing::straight_inputs;

constexpr double kDt = 0.01;

class ControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Lane steps in these tests are the point: each frame is taken as it is (the filter has its own tests), so
    // these run on dead reckoning; the Kalman estimator's stages are tested in ControllerKalman below and in
    // lane_estimator_test.cpp.
    params.estimator_kalman = false;
    params.lane_filter_gain = 1.0;
    params.camera_latency_s = 0.0;  // the hand-made frames arrive the moment they are taken
    ASSERT_EQ(ctl.configure(mkz(), params, constant_table()), ConfigureStatus::kOk);
  }

  // Runs n cycles of `make(t)`; the EPS follows the command perfectly with one cycle of delay while requested.
  template <typename Make>
  void run(int n, Make make) {
    for (int i = 0; i < n; ++i) {
      Inputs in = make(t);
      in.swa_meas_deg = swa_deg;
      ctl.step(in, out);
      if (out.steer_request) swa_deg = out.swa_cmd_deg;
      t += kDt;
    }
  }
  void engage(double speed = 20.0, double offset = 0.0) {
    run(3, [&](double tt) { return straight_inputs(tt, speed, offset, 0.0); });
    ASSERT_EQ(out.mode, Mode::kActive);
  }

  ControllerParams params{};
  Controller ctl;
  Outputs out;
  double t = 100.0;
  double swa_deg = 0.0;
};

TEST(ControllerConfigure, RejectsBadVehicleParamsTablePeriodAndOversteer) {
  Controller c;
  VehicleParams v = mkz();
  v.mass_kg = 0.0;
  EXPECT_EQ(c.configure(v, ControllerParams{}, constant_table()), ConfigureStatus::kBadVehicle);
  v = mkz();
  v.max_swa_rate_rad_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.configure(v, ControllerParams{}, constant_table()), ConfigureStatus::kBadVehicle);
  ControllerParams p;
  p.preview_time_s = -0.1;
  EXPECT_EQ(c.configure(mkz(), p, constant_table()), ConfigureStatus::kBadParams);
  p = ControllerParams{};
  p.speed_max_mps = 3.0;  // below engage_speed_min
  EXPECT_EQ(c.configure(mkz(), p, constant_table()), ConfigureStatus::kBadParams);
  EXPECT_EQ(c.configure(mkz(), ControllerParams{}, GainTable{}), ConfigureStatus::kBadGainTable);
  // A table solved for 20 ms in a 10 ms loop, and one that does not say what it was solved for.
  EXPECT_EQ(c.configure(mkz(), ControllerParams{}, constant_table({0.1, 0.02, 0.5, 0.03}, 0.02)),
            ConfigureStatus::kPeriodMismatch);
  EXPECT_EQ(c.configure(mkz(), ControllerParams{}, constant_table({0.1, 0.02, 0.5, 0.03}, 0.0)),
            ConfigureStatus::kPeriodMismatch);
  // Rear axle much softer: Kv = 1.4224 * 2080 * (1/155494.663 - 1/40000) / 2.8448 = -0.01965; L + Kv 40^2 < 0.
  v = mkz();
  v.cr_axle_n_per_rad = 40000.0;
  EXPECT_EQ(c.configure(v, ControllerParams{}, constant_table()), ConfigureStatus::kOversteerLimit);
  EXPECT_FALSE(c.configured());
}

TEST(ControllerConfigure, UnconfiguredStepReportsFaultAndCommandsNothing) {
  Controller c;
  Outputs o;
  c.step(straight_inputs(0.0, 20.0, 0.0, 30.0), o);
  EXPECT_EQ(o.mode, Mode::kFault);
  EXPECT_FALSE(o.steer_request);
  EXPECT_EQ(o.swa_cmd_deg, 0.0);
  EXPECT_EQ(o.fault_bits, fault_bit::fault_latched);
}

TEST_F(ControllerTest, PassiveCommandFollowsTheMeasuredAngle) {
  Inputs in = straight_inputs(t, 20.0, 0.0, 7.5);
  in.lka_request = false;
  ctl.step(in, out);
  EXPECT_EQ(out.mode, Mode::kOff);
  EXPECT_FALSE(out.steer_request);
  EXPECT_DOUBLE_EQ(out.swa_cmd_deg, 7.5);
}

TEST_F(ControllerTest, PassiveCommandIsClampedToTheAngleLimit) {
  // At 20 m/s the MKZ angle limit is 0.341376 rad = 19.559 deg; the driver holds 100 deg.
  Inputs in = straight_inputs(t, 20.0, 0.0, 100.0);
  in.lka_request = false;
  ctl.step(in, out);
  EXPECT_NEAR(out.swa_cmd_deg, 0.341376 * kDegPerRad, 1e-9);
  EXPECT_FALSE(out.steer_request);
}

TEST_F(ControllerTest, EngageIsBumplessFromTheMeasuredAngle) {
  // OFF -> STANDBY -> ACTIVE with the wheel at 5 deg. Rate limit at 20 m/s: 0.56896 rad/s = 0.326 deg per cycle.
  const double step_deg = 0.56896 * kDegPerRad * kDt;
  ctl.step(straight_inputs(t, 20.0, 0.3, 5.0), out);
  t += kDt;
  EXPECT_EQ(out.mode, Mode::kStandby);
  EXPECT_FALSE(out.steer_request);
  EXPECT_DOUBLE_EQ(out.swa_cmd_deg, 5.0);
  ctl.step(straight_inputs(t, 20.0, 0.3, 5.0), out);
  EXPECT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(out.steer_request);
  EXPECT_LE(std::fabs(out.swa_cmd_deg - 5.0), step_deg + 1e-9);
  // The vehicle is 0.3 m left: it must steer right (negative), i.e. move down from 5 deg.
  EXPECT_LT(out.swa_cmd_deg, 5.0);
  EXPECT_GT(out.diag.e_d_m, 0.29);
}

TEST_F(ControllerTest, DoesNotEngageOutsideTheSpeedRangeOrWithDriverTorque) {
  run(5, [&](double tt) { return straight_inputs(tt, 3.0, 0.0, 0.0); });
  EXPECT_EQ(out.mode, Mode::kStandby);
  run(5, [&](double tt) { return straight_inputs(tt, 41.0, 0.0, 0.0); });
  EXPECT_EQ(out.mode, Mode::kStandby);
  run(5, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.driver_torque_nm = -2.5;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kStandby);
  // Below the override threshold but above the engage threshold (0.5 N*m): the driver is still steering.
  run(5, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.driver_torque_nm = 1.5;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kStandby);
  run(1, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.driver_torque_nm = -0.4;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kActive);
}

TEST_F(ControllerTest, OneLaneLineKeepsSteeringDegraded) {
  engage();
  run(10, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.2, 0.0);
    in.right_lane.health = Health::kStale;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(out.fault_bits & fault_bit::lane_degraded);
  EXPECT_TRUE(out.fault_bits & fault_bit::lane_right_invalid);
  EXPECT_NEAR(out.diag.e_d_m, 0.2, 1e-9);  // left line 1.6 m, minus half the remembered 3.6 m
}

TEST_F(ControllerTest, LaneLossHoldsOnDeadReckoningThenRampsOut) {
  engage(20.0, 0.2);
  // Lines vanish. For 1.0 s the controller keeps steering on the last centre, dead-reckoned.
  auto lost = [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.2, 0.0);
    in.left_lane.health = Health::kInvalid;
    in.right_lane.health = Health::kInvalid;
    return in;
  };
  run(99, lost);
  EXPECT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(out.fault_bits & fault_bit::lane_lost);
  EXPECT_TRUE(out.diag.target_valid);
  EXPECT_NEAR(out.diag.e_d_m, 0.2, 1e-9) << "straight on: the dead-reckoned centre stays 0.2 m right";
  run(1, lost);
  EXPECT_EQ(out.mode, Mode::kRampOut);
  EXPECT_TRUE(out.steer_request);
  // The EPS here follows the command exactly, so command and wheel already agree: the request drops next cycle.
  run(1, lost);
  EXPECT_EQ(out.mode, Mode::kStandby);
  EXPECT_FALSE(out.steer_request);
}

TEST_F(ControllerTest, RampOutMovesTowardsTheMeasuredAngleAtABoundedRateThenDropsTheRequest) {
  engage();
  // The driver switches off while the wheel sits at 0 and the last command is at +3 deg.
  run(1, [&](double tt) { return straight_inputs(tt, 20.0, -0.5, 0.0); });  // some command
  Inputs in = straight_inputs(t, 20.0, 0.0, 0.0);
  in.lka_request = false;
  // Hold the measured wheel at -4 deg (driver) and watch the command move there.
  const double rate_deg_s = 0.56896 * kDegPerRad;  // rate limit at 20 m/s (below the 90 deg/s ramp rate)
  double prev = out.swa_cmd_deg;
  int cycles = 0;
  for (; cycles < 300; ++cycles) {
    in.time_s = t;
    in.swa_meas_deg = -4.0;
    ctl.step(in, out);
    t += kDt;
    if (!out.steer_request) break;
    EXPECT_EQ(out.mode, Mode::kRampOut);
    EXPECT_LE(std::fabs(out.swa_cmd_deg - prev), rate_deg_s * kDt + 1e-9);
    EXPECT_LE(out.swa_cmd_deg, prev + 1e-12) << "moves towards -4 only";
    prev = out.swa_cmd_deg;
  }
  EXPECT_EQ(out.mode, Mode::kOff);
  EXPECT_DOUBLE_EQ(out.swa_cmd_deg, -4.0);
  EXPECT_LT(cycles, 100) << "ended by agreement (within 1 deg), not by the 1 s timeout";
}

TEST_F(ControllerTest, DriverOverrideRampsOut) {
  engage();
  run(19, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.driver_torque_nm = 3.0;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kActive);
  run(1, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.driver_torque_nm = 3.0;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kRampOut);
  EXPECT_TRUE(out.fault_bits & fault_bit::driver_override);
}

TEST_F(ControllerTest, RampOutAfterAnOverrideEndsAtTheWheelAngleItBeganAtInsteadOfFollowingTheDriver) {
  // The driver keeps turning: the wheel is where the EPS holds the command plus a deflection that grows by
  // 0.5 deg per cycle. RAMP_OUT must take the command to the angle measured when it began and hand back there.
  // Following the measured angle instead would chase the driver (the gap never closes) until ramp_out_time_s.
  engage();
  const double rate_step_deg = 0.56896 * kDegPerRad * kDt;  // MKZ at 20 m/s, 0.326 deg per cycle
  double deflection_deg = 0.0;
  int ramp_cycles = 0;
  double target_deg = 0.0;
  double last_cmd_deg = swa_deg;
  for (int i = 0; i < 300 && out.mode != Mode::kStandby; ++i) {
    deflection_deg += 0.5;
    Inputs in = straight_inputs(t, 20.0, 0.0, 0.0);
    in.driver_torque_nm = 3.0;
    in.swa_meas_deg = swa_deg + deflection_deg;
    const bool was_ramping = out.mode == Mode::kRampOut;
    ctl.step(in, out);
    t += kDt;
    if (out.mode == Mode::kRampOut) {
      if (!was_ramping) target_deg = in.swa_meas_deg;
      ++ramp_cycles;
      EXPECT_TRUE(out.steer_request);
      EXPECT_LE(out.swa_cmd_deg, target_deg + 1e-9) << "never past where the ramp began";
      EXPECT_GE(out.swa_cmd_deg, last_cmd_deg - 1e-9) << "moving towards it, not away";
    }
    if (out.steer_request) swa_deg = out.swa_cmd_deg;
    last_cmd_deg = out.swa_cmd_deg;
  }
  ASSERT_EQ(out.mode, Mode::kStandby);
  EXPECT_FALSE(out.steer_request);
  ASSERT_GT(target_deg, 5.0);  // the override took 0.2 s = 20 cycles of 0.5 deg to be seen
  // The gap closes at the rate limit, and agreement (1 deg) ends the ramp one step short of the target at most.
  EXPECT_LE(ramp_cycles, static_cast<int>(std::ceil(target_deg / rate_step_deg)) + 2);
  EXPECT_LT(ramp_cycles, 100) << "ended by agreement, not by ramp_out_time_s";
}

TEST_F(ControllerTest, StaleSpeedRampsOut) {
  engage();
  run(1, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.speed_health = Health::kStale;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kRampOut);
  EXPECT_TRUE(out.fault_bits & fault_bit::speed_invalid);
  EXPECT_DOUBLE_EQ(out.diag.speed_used_mps, 20.0) << "the last valid speed is kept";
}

TEST_F(ControllerTest, E2eFailureFaultsAndLatchesUntilTheSwitchCycles) {
  engage();
  run(1, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.e2e.eps_status = true;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kFault);
  EXPECT_FALSE(out.steer_request);
  EXPECT_TRUE(out.fault_bits & fault_bit::e2e_failure);
  EXPECT_TRUE(out.fault_bits & fault_bit::fault_latched);
  run(50, [&](double tt) { return straight_inputs(tt, 20.0, 0.0, 0.0); });
  EXPECT_EQ(out.mode, Mode::kFault) << "cause gone, switch still on: latched";
  run(1, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.lka_request = false;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kOff);
  run(2, [&](double tt) { return straight_inputs(tt, 20.0, 0.0, 0.0); });
  EXPECT_EQ(out.mode, Mode::kActive);
}

TEST_F(ControllerTest, EpsFaultStateFaults) {
  engage();
  run(1, [&](double tt) {
    Inputs in = straight_inputs(tt, 20.0, 0.0, 0.0);
    in.eps_state = EpsState::kFault;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kFault);
  EXPECT_TRUE(out.fault_bits & fault_bit::eps_fault);
}

TEST_F(ControllerTest, TimeGoingBackwardsIsATimingFaultAndMovesNothing) {
  engage();
  const double before = out.swa_cmd_deg;
  t -= 1.0;
  Inputs in = straight_inputs(t, 20.0, -0.5, 0.0);
  in.swa_meas_deg = swa_deg;
  ctl.step(in, out);
  EXPECT_TRUE(out.fault_bits & fault_bit::time_invalid);
  EXPECT_EQ(out.mode, Mode::kRampOut);
  EXPECT_EQ(out.diag.dt_s, 0.0);
  EXPECT_DOUBLE_EQ(out.swa_cmd_deg, before);
}

TEST_F(ControllerTest, HugeTimeStepIsCappedAndFlagged) {
  engage();
  t += 5.0;
  run(1, [&](double tt) { return straight_inputs(tt, 20.0, 0.0, 0.0); });
  EXPECT_TRUE(out.fault_bits & fault_bit::time_invalid);
  EXPECT_DOUBLE_EQ(out.diag.dt_s, params.max_dt_s);
  EXPECT_EQ(out.mode, Mode::kRampOut);
}

TEST_F(ControllerTest, NonFiniteTimeIsRejected) {
  engage();
  Inputs in = straight_inputs(t, 20.0, 0.0, 0.0);
  in.time_s = std::numeric_limits<double>::quiet_NaN();
  ctl.step(in, out);
  EXPECT_TRUE(out.fault_bits & fault_bit::time_invalid);
  EXPECT_TRUE(std::isfinite(out.swa_cmd_deg));
  EXPECT_NE(out.mode, Mode::kActive);
}

TEST_F(ControllerTest, InternalNonFiniteFaultsWithFiniteOutputs) {
  // Every input is plausible, but the vehicle is absurd: m = 2.6e305 kg makes the sideslip factor
  // lr - lf m v^2 / (C_r L) = -3.344e302 m at 20 m/s, so on a curve of kappa ~ 0.16 (c2 = 0.1, the largest
  // accepted) the lateral-velocity estimate is ~ -1.1e303 m/s (finite), and k2 = 1e6 (the largest gain a table may
  // hold) turns it into delta_fb ~ 1.1e309 = inf. Nothing non-finite may come out.
  // (Without the return path, which would otherwise start at that error and leave a zero tracking error.)
  VehicleParams v = mkz();
  v.mass_kg = 2.6e305;
  ControllerParams p;
  p.return_path_enabled = false;
  p.camera_latency_s = 0.0;    // the hand-made frames arrive the moment they are taken
  p.estimator_kalman = false;  // the steady-state lateral velocity is dead reckoning's
  Controller c;
  ASSERT_EQ(c.configure(v, p, constant_table({0.1, 1e6, 0.5, 0.03})), ConfigureStatus::kOk);
  Outputs o;
  for (int i = 0; i < 3; ++i) {
    Inputs in = straight_inputs(10.0 + i * kDt, 20.0, 0.0, 0.0);
    in.left_lane.c2_per_m = 0.1;
    in.right_lane.c2_per_m = 0.1;
    c.step(in, o);
  }
  EXPECT_EQ(o.mode, Mode::kFault);
  EXPECT_TRUE(o.fault_bits & fault_bit::internal_non_finite);
  EXPECT_TRUE(std::isfinite(o.swa_cmd_deg));
  EXPECT_TRUE(std::isfinite(o.diag.delta_fb_rad));
  EXPECT_FALSE(o.steer_request);
}

TEST_F(ControllerTest, LimitConflictHandsTheWheelBack) {
  // Engage at 5 m/s with the wheel at 200 deg (limit there: 45.5168 * 3 / 25 rad = 312.9 deg), then the speed reads
  // 30 m/s: the angle limit drops to 8.7 deg, far more than one rate step below the command.
  swa_deg = 200.0;
  run(3, [&](double tt) { return straight_inputs(tt, 5.0, 0.0, 0.0); });
  ASSERT_EQ(out.mode, Mode::kActive);
  run(1, [&](double tt) { return straight_inputs(tt, 30.0, 0.0, 200.0); });
  EXPECT_TRUE(out.fault_bits & fault_bit::limit_conflict);
  EXPECT_EQ(out.mode, Mode::kStandby);
  EXPECT_FALSE(out.steer_request);
  EXPECT_LE(std::fabs(out.swa_cmd_deg), out.diag.swa_limit_deg);
}

TEST_F(ControllerTest, ReturnPathStartsAtTheVehicleAndRestartsWhenTheCentreJumps) {
  engage(20.0, 0.4);
  EXPECT_NEAR(out.diag.return_path_offset_m, 0.4, 0.01) << "engaged 0.4 m left: the path starts there";
  run(20, [&](double tt) { return straight_inputs(tt, 20.0, 0.4, 0.0); });
  EXPECT_LT(out.diag.return_path_offset_m, 0.4);
  // The camera now says the vehicle is 1.4 m left (a re-detected line): the path restarts at the vehicle, and the
  // command never moves faster than the rate limit.
  const double rate_step_deg = 0.56896 * kDegPerRad * kDt;
  double prev = out.swa_cmd_deg;
  run(1, [&](double tt) { return straight_inputs(tt, 20.0, 1.4, 0.0); });
  EXPECT_NEAR(out.diag.return_path_offset_m, 1.4, 0.01);
  EXPECT_LE(std::fabs(out.swa_cmd_deg - prev), rate_step_deg + 1e-9);
  for (int i = 0; i < 50; ++i) {
    prev = out.swa_cmd_deg;
    run(1, [&](double tt) { return straight_inputs(tt, 20.0, 1.4, 0.0); });
    EXPECT_LE(std::fabs(out.swa_cmd_deg - prev), rate_step_deg + 1e-9);
  }
}

TEST_F(ControllerTest, ResetForgetsEverything) {
  engage();
  ctl.reset();
  ctl.step(straight_inputs(t, 20.0, 0.0, 0.0), out);
  EXPECT_EQ(out.mode, Mode::kStandby);
  EXPECT_EQ(out.diag.dt_s, 0.0);
}

}  // namespace
}  // namespace latctl::core

namespace latctl::core {
namespace {

// The same stages on the Kalman estimator (the default): the lane's availability, the degraded one-line centre, the
// hold on prediction alone and its end. The frames here stand still while the car's model moves, so the geometry is
// checked to the centimetre, not to the nanometre.
class ControllerKalman : public ::testing::Test {
 protected:
  void SetUp() override {
    params.camera_latency_s = 0.0;  // the hand-made frames arrive the moment they are taken
    ASSERT_TRUE(params.estimator_kalman);
    ASSERT_EQ(ctl.configure(testing::mkz(), params, constant_table()), ConfigureStatus::kOk);
  }
  template <typename Make>
  void run(int n, Make make) {
    for (int i = 0; i < n; ++i) {
      Inputs in = make(t);
      in.swa_meas_deg = 0.0;  // the wheel stays straight: the frames (which do not move) stay right
      ctl.step(in, out);
      t += kDt;
    }
  }
  ControllerParams params{};
  Controller ctl;
  Outputs out;
  double t = 100.0;
};

TEST_F(ControllerKalman, EngagesOnTheEstimatedCentreAndOneLineKeepsSteeringDegraded) {
  run(3, [&](double tt) { return testing::straight_inputs(tt, 20.0, 0.2, 0.0); });
  ASSERT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(ctl.estimator().initialised());
  EXPECT_NEAR(out.diag.e_d_m, 0.2, 0.01);
  run(50, [&](double tt) {
    Inputs in = testing::straight_inputs(tt, 20.0, 0.2, 0.0);
    in.right_lane.health = Health::kStale;
    return in;
  });
  EXPECT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(out.fault_bits & fault_bit::lane_degraded);
  EXPECT_TRUE(out.fault_bits & fault_bit::lane_right_invalid);
  EXPECT_NEAR(out.diag.e_d_m, 0.2, 0.01);  // left line 1.6 m, minus half the remembered 3.6 m
}

TEST_F(ControllerKalman, LaneLossHoldsOnThePredictionThenRampsOutAndDropsTheLane) {
  run(3, [&](double tt) { return testing::straight_inputs(tt, 20.0, 0.2, 0.0); });
  ASSERT_EQ(out.mode, Mode::kActive);
  auto lost = [&](double tt) {
    Inputs in = testing::straight_inputs(tt, 20.0, 0.2, 0.0);
    in.left_lane.health = Health::kInvalid;
    in.right_lane.health = Health::kInvalid;
    return in;
  };
  run(99, lost);  // lane_hold_time_s = 1 s
  EXPECT_EQ(out.mode, Mode::kActive);
  EXPECT_TRUE(out.fault_bits & fault_bit::lane_lost);
  EXPECT_TRUE(out.diag.target_valid);
  EXPECT_NEAR(out.diag.e_d_m, 0.2, 0.02) << "straight on, wheel straight: the predicted centre stays 0.2 m right";
  run(1, lost);
  EXPECT_EQ(out.mode, Mode::kRampOut);
  EXPECT_FALSE(ctl.estimator().initialised()) << "after the hold the lane is dropped, not predicted on";
  // The lines come back: the next frame starts the lane again and the controller can engage from STANDBY.
  run(20, [&](double tt) { return testing::straight_inputs(tt, 20.0, 0.2, 0.0); });
  EXPECT_TRUE(ctl.estimator().initialised());
  EXPECT_NEAR(out.diag.e_d_m, 0.2, 0.01);
}

TEST_F(ControllerKalman, ANonFiniteEstimateStartsTheLaneOverAndNothingNonFiniteComesOut) {
  // An absurd but accepted vehicle (both axles at 1e308 N/rad: the model's Cf + Cr overflows) makes the prediction
  // non-finite.
  VehicleParams v = testing::mkz();
  v.cf_axle_n_per_rad = 1e308;
  v.cr_axle_n_per_rad = 1e308;
  Controller c;
  ASSERT_EQ(c.configure(v, params, constant_table()), ConfigureStatus::kOk);
  Outputs o;
  for (int i = 0; i < 20; ++i) {
    c.step(testing::straight_inputs(10.0 + i * kDt, 20.0, 0.0, 0.0), o);
    EXPECT_TRUE(std::isfinite(o.swa_cmd_deg));
    EXPECT_TRUE(std::isfinite(o.diag.e_d_m));
  }
  EXPECT_GT(c.estimator().non_finite(), 0u);
}

}  // namespace
}  // namespace latctl::core
