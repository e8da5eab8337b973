// Torque-mode EPS: the static balance against the hands, the free response of J, B, k against its closed form, the
// transport delay and motor lag, the self-aligning torque's sign and size, the end stops, no assist without request
// or in a fault, and command hygiene. Every expected value comes from the equations, not from a run.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "latctl/plant/torque_eps.hpp"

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

void run(TorqueEps& eps, int from, int n, double fyf = 0.0, EpsState state = EpsState::ready,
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
  run(eps, 0, 3000, 0.0, EpsState::ready, &x);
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
    eps.step(i * kDt, kDt, 0.0, EpsState::ready, 0.0);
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
    run(eps, 0, 2000, 0.0, EpsState::ready, &x);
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
  run(off, 0, 500, 0.0, EpsState::ready, &x);
  for (const double a : x) ASSERT_EQ(a, 0.2);
  EXPECT_EQ(off.motor_torque_nm(), 0.0);
  EXPECT_FALSE(off.following());

  TorqueEps faulted(p, 0.0);
  faulted.command(0.0, 1.0, true);
  run(faulted, 0, 500, 0.0, EpsState::fault);
  EXPECT_EQ(faulted.motor_torque_nm(), 0.0);
  EXPECT_EQ(faulted.swa_rad(), 0.0);

  // Following, then a fault: the torque is gone in the first faulted step.
  TorqueEps eps(p, 0.0);
  eps.command(0.0, 1.0, true);
  run(eps, 0, 500);
  EXPECT_TRUE(eps.following());
  EXPECT_NEAR(eps.motor_torque_nm(), 4.0, 1e-9);
  eps.step(0.5, kDt, 0.0, EpsState::fault, 0.0);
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

}  // namespace
}  // namespace latctl::plant
