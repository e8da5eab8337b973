// Torque-mode EPS: the static balance against the hands, the free response of J, B, k against its closed form, the
// transport delay and motor lag, the self-aligning torque's sign and size (alone and in a steady turn of the whole
// plant), the end stops, no assist without request or in a fault, command hygiene, and a PID on angle closing the
// loop through the plant. Every expected value comes from the equations, not from a run.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <variant>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/plant/plant.hpp"
#include "latctl/plant/torque_eps.hpp"
#include "support/test_paths.hpp"

namespace latctl::plant {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 1e-3;

TorqueEpsParams params() {
  TorqueEpsParams p;
  p.inertia_kgm2 = 0.05;
  p.damping_nm_s_per_rad = 0.8;
  p.hands_stiffness_nm_per_rad = 10.0;
  p.hands_damping_nm_s_per_rad = 0.2;
  p.pneumatic_trail_m = 0.025;
  p.mechanical_trail_m = 0.015;
  p.full_command_torque_nm = 4.0;
  p.motor_bandwidth_hz = 15.0;
  p.transport_delay_s = 0.02;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 470.0 * kDeg;
  return p;
}

void run(TorqueEps& eps, int from, int n, double fyf = 0.0, EpsState state = EpsState::kReady,
         std::vector<double>* angle = nullptr) {
  for (int i = from; i < from + n; ++i) {
    eps.step(i * kDt, kDt, 0.0, state, fyf);
    if (angle) angle->push_back(eps.swa_rad());
  }
}

TEST(TorqueEps, ConstantAssistAgainstTheHandsSettlesAtTorqueOverStiffness) {
  const TorqueEpsParams p = params();
  TorqueEps eps(p, 0.1);  // the hands hold at 0.1 rad
  eps.command(0.0, 0.5, true);
  run(eps, 0, 5000);
  // 0.5 * 4 N*m against 10 N*m/rad: 0.2 rad beyond the hands.
  EXPECT_NEAR(eps.swa_rad(), 0.1 + 2.0 / 10.0, 1e-9);
  EXPECT_NEAR(eps.swa_rate_rad_s(), 0.0, 1e-9);
  EXPECT_NEAR(eps.motor_torque_nm(), 2.0, 1e-12);
  EXPECT_NEAR(eps.motor_torque_fraction(), 0.5, 1e-12);
}

TEST(TorqueEps, FreeResponseHasTheNaturalFrequencyAndDampingOfInertiaSpringAndDampers) {
  TorqueEpsParams p = params();
  p.hands_stiffness_nm_per_rad = 20.0;
  p.damping_nm_s_per_rad = 0.15;
  p.hands_damping_nm_s_per_rad = 0.05;
  const double wn = std::sqrt(20.0 / 0.05);                            // 20 rad/s
  const double zeta = (0.15 + 0.05) / (2.0 * std::sqrt(20.0 * 0.05));  // 0.1
  TorqueEps eps(p, 0.1);
  eps.hold_hands_at(0.0);  // released from 0.1 rad against the hands
  std::vector<double> x{eps.swa_rad()};
  run(eps, 0, 3000, 0.0, EpsState::kReady, &x);
  std::vector<double> crossings;
  std::vector<double> peaks;  // positive extrema
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    if ((x[i - 1] > 0.0) != (x[i] > 0.0)) {
      crossings.push_back((static_cast<double>(i) - 1.0 + x[i - 1] / (x[i - 1] - x[i])) * kDt);
    }
    if (x[i] > 0.0 && x[i] >= x[i - 1] && x[i] > x[i + 1]) peaks.push_back(x[i]);
  }
  peaks.insert(peaks.begin(), x[0]);
  ASSERT_GE(crossings.size(), 10u);
  ASSERT_GE(peaks.size(), 5u);
  // Zero crossings are pi / wd apart; successive positive peaks shrink by exp(-2 pi zeta / sqrt(1 - zeta^2)).
  const double half_period = (crossings[9] - crossings[1]) / 8.0;
  const double wd = kPi / half_period;
  const double decrement = std::log(peaks[0] / peaks[4]) / 4.0;
  const double zeta_measured = decrement / std::sqrt(4.0 * kPi * kPi + decrement * decrement);
  const double wn_measured = wd / std::sqrt(1.0 - zeta_measured * zeta_measured);
  EXPECT_NEAR(wn_measured / wn, 1.0, 2e-3) << wn_measured;
  EXPECT_NEAR(zeta_measured / zeta, 1.0, 1e-2) << zeta_measured;
  RecordProperty("wn_measured_rad_s", std::to_string(wn_measured));
  RecordProperty("zeta_measured", std::to_string(zeta_measured));
}

TEST(TorqueEps, AssistStartsExactlyAfterTheDelayAndRisesWithTheMotorLag) {
  TorqueEpsParams p = params();
  const double tau = 0.01;
  p.motor_bandwidth_hz = 1.0 / (2.0 * kPi * tau);
  TorqueEps eps(p, 0.0);
  eps.command(0.0, 0.5, true);
  for (int i = 0; i < 100; ++i) {
    eps.step(i * kDt, kDt, 0.0, EpsState::kReady, 0.0);
    const double t_end = (i + 1) * kDt;
    // The step that starts at t = 20 ms is the first to see the command.
    const double expected = t_end <= 0.02 + 1e-12 ? 0.0 : 2.0 * (1.0 - std::exp(-(t_end - 0.02) / tau));
    ASSERT_NEAR(eps.motor_torque_nm(), expected, 1e-12) << "step " << i;
    if (i == 29) {  // one time constant after the onset: 63 %
      EXPECT_NEAR(eps.motor_torque_fraction() / 0.5, 1.0 - std::exp(-1.0), 1e-12);
    }
  }
}

TEST(TorqueEps, AligningTorqueTurnsTheWheelBackAndBalancesTheHands) {
  const TorqueEpsParams p = params();
  TorqueEps eps(p, 0.0);
  // A leftward front force (a wheel steered left) turns the wheel right: -(0.025 + 0.015) * 1000 / 16 = -2.5 N*m.
  EXPECT_NEAR(eps.aligning_torque_nm(1000.0), -2.5, 1e-12);
  EXPECT_NEAR(eps.aligning_torque_nm(-1000.0), 2.5, 1e-12);
  run(eps, 0, 5000, 1000.0);
  EXPECT_NEAR(eps.swa_rad(), -2.5 / 10.0, 1e-9);
}

TEST(TorqueEps, EndStopsHold) {
  TorqueEpsParams p = params();
  p.max_swa_rad = 0.5;
  p.hands_stiffness_nm_per_rad = 0.0;  // hands off: nothing but the stop holds the wheel
  p.hands_damping_nm_s_per_rad = 0.0;
  for (const double u : {1.0, -1.0}) {
    TorqueEps eps(p, 0.0);
    eps.command(0.0, u, true);
    std::vector<double> x;
    run(eps, 0, 2000, 0.0, EpsState::kReady, &x);
    for (const double a : x) ASSERT_LE(std::abs(a), 0.5);
    EXPECT_EQ(eps.swa_rad(), u * 0.5);
    EXPECT_EQ(eps.swa_rate_rad_s(), 0.0);
    EXPECT_NEAR(eps.motor_torque_nm(), u * 4.0, 1e-9);
  }
}

TEST(TorqueEps, NoAssistWithoutTheRequestOrInAFault) {
  const TorqueEpsParams p = params();
  TorqueEps off(p, 0.2);
  off.command(0.0, 1.0, false);
  std::vector<double> x;
  run(off, 0, 500, 0.0, EpsState::kReady, &x);
  for (const double a : x) ASSERT_EQ(a, 0.2);
  EXPECT_EQ(off.motor_torque_nm(), 0.0);
  EXPECT_FALSE(off.following());

  TorqueEps faulted(p, 0.0);
  faulted.command(0.0, 1.0, true);
  run(faulted, 0, 500, 0.0, EpsState::kFault);
  EXPECT_EQ(faulted.motor_torque_nm(), 0.0);
  EXPECT_EQ(faulted.swa_rad(), 0.0);

  // Following, then a fault: the torque is gone in the first faulted step.
  TorqueEps eps(p, 0.0);
  eps.command(0.0, 1.0, true);
  run(eps, 0, 500);
  EXPECT_TRUE(eps.following());
  EXPECT_NEAR(eps.motor_torque_nm(), 4.0, 1e-9);
  eps.step(0.5, kDt, 0.0, EpsState::kFault, 0.0);
  EXPECT_EQ(eps.motor_torque_nm(), 0.0);
  EXPECT_FALSE(eps.following());

  // A dropped request lets the torque fall with the motor's lag: exp(-dt / tau) per step.
  TorqueEps drop(p, 0.0);
  drop.command(0.0, 1.0, true);
  run(drop, 0, 500);
  drop.command(0.5, 1.0, false);
  run(drop, 500, 21);  // the step at 0.52 s is the first without the request
  const double tau = 1.0 / (2.0 * kPi * 15.0);
  EXPECT_NEAR(drop.motor_torque_nm(), 4.0 * std::exp(-kDt / tau), 1e-6);
}

TEST(TorqueEps, IgnoresNonFiniteCommandsAndClampsTheRest) {
  const TorqueEpsParams p = params();
  TorqueEps eps(p, 0.0);
  eps.command(0.0, 0.5, true);
  eps.command(0.0, std::numeric_limits<double>::quiet_NaN(), true);
  eps.command(0.0, std::numeric_limits<double>::infinity(), true);
  run(eps, 0, 1000);
  EXPECT_NEAR(eps.motor_torque_fraction(), 0.5, 1e-12);
  eps.command(1.0, 3.0, true);
  run(eps, 1000, 1000);
  EXPECT_NEAR(eps.motor_torque_fraction(), 1.0, 1e-12);
  eps.command(2.0, -7.0, true);
  run(eps, 2000, 1000);
  EXPECT_NEAR(eps.motor_torque_fraction(), -1.0, 1e-12);
}

TEST(TorqueEps, ReportsTheAngleThroughItsOffsetSensor) {
  TorqueEpsParams p = params();
  p.angle_sensor_offset_rad = 1.0 * kDeg;
  TorqueEps eps(p, 3.0 * kDeg);
  EXPECT_EQ(eps.swa_rad(), 3.0 * kDeg);
  EXPECT_NEAR(eps.measured_swa_rad(), 4.0 * kDeg, 1e-15);
}

TEST(TorqueEps, RefusesImpossibleParameters) {
  TorqueEpsParams p = params();
  p.inertia_kgm2 = 0.0;
  EXPECT_THROW(TorqueEps(p, 0.0), std::invalid_argument);
  p = params();
  p.hands_stiffness_nm_per_rad = -1.0;
  EXPECT_THROW(TorqueEps(p, 0.0), std::invalid_argument);
  p = params();
  p.max_swa_rad = 0.0;
  EXPECT_THROW(TorqueEps(p, 0.0), std::invalid_argument);
}

// --- in the plant ----------------------------------------------------------------------------------------------

struct CarSetup {
  core::VehicleParams vehicle;
  PlantParams params;
};

CarSetup mkz_torque() {
  const auto f = config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string());
  CarSetup s{f.vehicle, plant_params(f)};
  s.params.steering.mode = SteeringMode::kTorque;
  return s;
}

Scenario straight(double speed_mps, double duration_s) {
  Scenario sc;
  sc.name = "straight";
  sc.duration_s = duration_s;
  sc.segments = {{SegmentKind::kStraight, 3000.0, 0.0, 0.0}};
  sc.speed = SpeedProfile({0.0}, {speed_mps});
  return sc;
}

// Hands off, a constant command: the car settles in a steady left turn where the assist balances the aligning
// torque alone, u * T_full = trail * F_yf / ratio, and the front force is what the steady turn needs:
// F_yf cos(delta) = m v r lr / L. Released, the aligning torque brings the wheel back to the centre.
TEST(PlantTorque, SteadyTurnAssistBalancesTheAligningTorqueAndReleaseReturnsTheWheel) {
  CarSetup s = mkz_torque();
  s.params.steering.torque.hands_stiffness_nm_per_rad = 0.0;
  s.params.steering.torque.hands_damping_nm_s_per_rad = 0.0;
  const core::VehicleParams& v = s.vehicle;
  const TorqueEpsParams& tq = s.params.steering.torque;
  Plant p(v, s.params, straight(20.0, 20.0), 1);
  const double u = 0.2;
  p.command_steering_torque(u, true);
  p.advance_to(10.0);
  const Truth held = p.truth();
  EXPECT_TRUE(held.eps_following);
  ASSERT_GT(held.swa_rad, 0.0);  // + command steers left
  ASSERT_GT(held.state.r_rad_s, 0.0);
  const double delta = held.front_wheel_angle_rad;
  const double fyf = v.mass_kg * 20.0 * held.state.r_rad_s * v.lr_m / (v.wheelbase_m() * std::cos(delta));
  const double trail = tq.pneumatic_trail_m + tq.mechanical_trail_m;
  EXPECT_NEAR(trail * fyf / v.steering_ratio, u * tq.full_command_torque_nm, 1e-3 * u * tq.full_command_torque_nm);
  EXPECT_NEAR(held.eps_motor_torque_nm, u * tq.full_command_torque_nm, 1e-9);
  EXPECT_NEAR(held.eps_motor_torque_fraction, u, 1e-12);
  RecordProperty("held_swa_deg", std::to_string(held.swa_rad / kDeg));
  RecordProperty("held_ay_mps2", std::to_string(held.lateral_accel_mps2));
  RecordProperty("aligning_balance_rel_err",
                 std::to_string(trail * fyf / v.steering_ratio / (u * tq.full_command_torque_nm) - 1.0));

  p.command_steering_torque(0.0, false);
  p.advance_to(10.05);
  EXPECT_LT(p.truth().swa_rad, held.swa_rad);  // moving back towards the centre
  p.advance_to(14.0);
  EXPECT_LT(std::abs(p.truth().swa_rad), 0.05 * held.swa_rad);
  EXPECT_NEAR(p.truth().eps_motor_torque_nm, 0.0, 1e-12);  // decayed with the motor lag
}

// A PID on the measured angle (the rate from the status message as its D term), run at the controller's 100 Hz,
// reads EPS_STATUS from the plant's messages and commands torque: a 5 deg steering-wheel step at 20 m/s.
TEST(PlantTorque, AnAngleLoopOnTheTorqueCommandTracksAFiveDegreeStep) {
  const CarSetup s = mkz_torque();
  Plant p(s.vehicle, s.params, straight(20.0, 6.0), 1);
  const double ref = 5.0 * kDeg;
  const double kp = 2.0;   // per rad of error: 16 N*m/rad of stiffness, against ~25 of aligning torque and hands
  const double ki = 15.0;  // per rad*s
  const double kd = 0.05;  // per rad/s
  double integral = 0.0;
  double peak = 0.0;
  double worst_after_settle = 0.0;
  double max_reported_mismatch = 0.0;
  double last_outside_band_s = 0.0;
  for (int cycle = 1; cycle <= 500; ++cycle) {
    p.advance_to(cycle * 0.01);
    const EpsSample* last = nullptr;
    std::vector<SensorMessage> msgs = p.take_messages();
    for (const SensorMessage& m : msgs) {
      if (const auto* e = std::get_if<EpsSample>(&m)) last = e;
    }
    ASSERT_NE(last, nullptr);
    max_reported_mismatch =
        std::max(max_reported_mismatch, std::abs(last->motor_torque_nm - p.truth().eps_motor_torque_nm));
    const double err = ref - last->swa_rad;
    integral += err * 0.01;
    p.command_steering_torque(kp * err + ki * integral - kd * last->swa_rate_rad_s, true);
    const double swa = p.truth().swa_rad;
    peak = std::max(peak, swa);
    if (cycle * 0.01 >= 2.5) worst_after_settle = std::max(worst_after_settle, std::abs(swa - ref));
    if (std::abs(swa - ref) > 0.05 * ref) last_outside_band_s = cycle * 0.01;
  }
  EXPECT_LT(peak, 1.25 * ref) << "overshoot " << (peak / ref - 1.0);
  EXPECT_LT(worst_after_settle, 0.05 * ref);
  EXPECT_EQ(max_reported_mismatch, 0.0);  // the status message carries the motor torque of its sample time
  RecordProperty("overshoot", std::to_string(peak / ref - 1.0));
  RecordProperty("settle_5pct_s", std::to_string(last_outside_band_s));
}

TEST(PlantTorque, EachPlantRefusesTheOtherModesCommand) {
  const CarSetup t = mkz_torque();
  Plant torque(t.vehicle, t.params, straight(20.0, 1.0), 1);
  EXPECT_THROW(torque.command_steering(0.1, true), std::logic_error);
  EXPECT_NO_THROW((void)torque.torque_eps());
  CarSetup a = mkz_torque();
  a.params.steering.mode = SteeringMode::kAngle;
  Plant angle(a.vehicle, a.params, straight(20.0, 1.0), 1);
  EXPECT_THROW(angle.command_steering_torque(0.1, true), std::logic_error);
  EXPECT_THROW((void)angle.torque_eps(), std::logic_error);
  angle.command_steering(0.1, true);
  angle.advance_to(0.5);
  EXPECT_EQ(angle.truth().eps_motor_torque_nm, 0.0);
}

TEST(PlantTorque, RefusesAWheelTooLightForTheIntegrationStep) {
  CarSetup s = mkz_torque();
  s.params.steering.torque.inertia_kgm2 = 0.005;
  s.params.steering.torque.damping_nm_s_per_rad = 20.0;  // 4000 1/s * 1 ms
  EXPECT_THROW(Plant(s.vehicle, s.params, straight(20.0, 1.0), 1), std::invalid_argument);
}

}  // namespace
}  // namespace latctl::plant
