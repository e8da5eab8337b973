// EPS actuator: transport delay, second-order response (overshoot and peak time of the closed form), the motor
// speed limit, the end stops, and the hold when steering is not requested or the EPS is faulted.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/plant/eps.hpp"

namespace latctl::plant {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kDt = 1e-3;

EpsParams params() {
  EpsParams p;
  p.natural_frequency_hz = 10.0;
  p.damping_ratio = 0.7;
  p.transport_delay_s = 0.02;
  p.max_swa_rad = 470.0 * kDeg;
  p.max_swa_rate_rad_s = 490.0 * kDeg;
  p.driver_compliance_rad_per_nm = 0.05;
  return p;
}

struct Trace {
  std::vector<double> angle;
  std::vector<double> rate;
};

// Runs n steps from t = 0 with a command issued at t = 0, constant torque and state.
Trace run(EpsActuator& eps, int n, double torque = 0.0, EpsState state = EpsState::kReady) {
  Trace tr;
  for (int i = 0; i < n; ++i) {
    eps.step(i * kDt, kDt, torque, state);
    tr.angle.push_back(eps.swa_rad());
    tr.rate.push_back(eps.swa_rate_rad_s());
  }
  return tr;
}

TEST(Eps, NothingMovesBeforeTheTransportDelay) {
  EpsActuator eps(params(), 0.0);
  eps.command(0.0, 5.0 * kDeg, true);
  const Trace tr = run(eps, 40);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(tr.angle[static_cast<std::size_t>(i)], 0.0) << "step " << i;
  EXPECT_GT(tr.angle[21], 0.0);  // the step starting at t = 20 ms sees the command
}

TEST(Eps, SmallStepShowsTheSecondOrderOvershootAndPeakTime) {
  const EpsParams p = params();
  EpsActuator eps(p, 0.0);
  const double step = 2.0 * kDeg;  // peak rate ~ 0.6 wn step = 75 deg/s: far from the 490 deg/s limit
  eps.command(0.0, step, true);
  const Trace tr = run(eps, 1000);
  std::size_t peak_i = 0;
  for (std::size_t i = 0; i < tr.angle.size(); ++i) {
    if (tr.angle[i] > tr.angle[peak_i]) peak_i = i;
  }
  const double z = p.damping_ratio;
  const double wn = 2.0 * 3.14159265358979323846 * p.natural_frequency_hz;
  const double overshoot = std::exp(-z * 3.14159265358979323846 / std::sqrt(1.0 - z * z));  // 4.60 %
  const double t_peak = 3.14159265358979323846 / (wn * std::sqrt(1.0 - z * z));             // 70 ms
  EXPECT_NEAR(tr.angle[peak_i] / step - 1.0, overshoot, 1e-4);
  EXPECT_NEAR((static_cast<double>(peak_i) + 1.0) * kDt, p.transport_delay_s + t_peak, 1.5e-3);
  EXPECT_NEAR(tr.angle.back(), step, 1e-9);
}

TEST(Eps, LargeStepIsRateLimited) {
  const EpsParams p = params();
  EpsActuator eps(p, 0.0);
  eps.command(0.0, 200.0 * kDeg, true);
  const Trace tr = run(eps, 2000);
  double prev = 0.0;
  int at_limit = 0;
  for (std::size_t i = 0; i < tr.angle.size(); ++i) {
    const double moved = (tr.angle[i] - prev) / kDt;
    ASSERT_LE(std::abs(moved), p.max_swa_rate_rad_s * (1.0 + 1e-12)) << "step " << i;
    ASSERT_LE(std::abs(tr.rate[i]), p.max_swa_rate_rad_s * (1.0 + 1e-12));
    if (std::abs(moved - p.max_swa_rate_rad_s) < 1e-9) ++at_limit;
    prev = tr.angle[i];
  }
  // 200 deg at 490 deg/s takes ~0.4 s at the limit.
  EXPECT_GT(at_limit, 300);
  EXPECT_NEAR(tr.angle.back(), 200.0 * kDeg, 1e-6);
}

TEST(Eps, EndStopsHoldBeyondTheAngleLimit) {
  const EpsParams p = params();
  EpsActuator eps(p, 460.0 * kDeg);
  eps.command(0.0, 600.0 * kDeg, true);
  const Trace tr = run(eps, 1000);
  for (const double a : tr.angle) ASSERT_LE(a, p.max_swa_rad + 1e-12);
  EXPECT_NEAR(tr.angle.back(), p.max_swa_rad, 1e-9);
}

TEST(Eps, HoldsTheWheelWhenSteeringIsNotRequested) {
  EpsActuator eps(params(), 3.0 * kDeg);
  eps.command(0.0, 30.0 * kDeg, false);
  const Trace tr = run(eps, 500);
  for (const double a : tr.angle) ASSERT_NEAR(a, 3.0 * kDeg, 1e-12);
  EXPECT_FALSE(eps.following());
}

TEST(Eps, HoldsWhereTheWheelWasWhenTheRequestDrops) {
  EpsActuator eps(params(), 0.0);
  eps.command(0.0, 10.0 * kDeg, true);
  for (int i = 0; i < 500; ++i) eps.step(i * kDt, kDt, 0.0, EpsState::kReady);
  EXPECT_TRUE(eps.following());
  const double at_drop = eps.swa_rad();
  eps.command(0.5, -40.0 * kDeg, false);
  for (int i = 500; i < 1500; ++i) eps.step(i * kDt, kDt, 0.0, EpsState::kReady);
  EXPECT_FALSE(eps.following());
  EXPECT_NEAR(eps.swa_rad(), at_drop, 1e-9);
  EXPECT_NEAR(at_drop, 10.0 * kDeg, 1e-6);
}

TEST(Eps, FaultStopsFollowingEvenWithTheRequestSet) {
  EpsActuator eps(params(), 0.0);
  eps.command(0.0, 20.0 * kDeg, true);
  const Trace tr = run(eps, 300, 0.0, EpsState::kFault);
  for (const double a : tr.angle) ASSERT_EQ(a, 0.0);
}

TEST(Eps, DriverTorqueDeflectsTheWheelByTheCompliance) {
  const EpsParams p = params();
  EpsActuator eps(p, 0.0);
  const Trace tr = run(eps, 1500, 3.0);  // hands holding, 3 N*m to the left
  EXPECT_NEAR(tr.angle.back(), 3.0 * p.driver_compliance_rad_per_nm, 1e-9);
  EpsActuator following(p, 0.0);
  following.command(0.0, 10.0 * kDeg, true);
  const Trace tf = run(following, 1500, -2.0);
  EXPECT_NEAR(tf.angle.back(), 10.0 * kDeg - 2.0 * p.driver_compliance_rad_per_nm, 1e-9);
}

TEST(Eps, AnOffsetAngleSensorMakesTheWheelSettleOffByItAndReportTheCommand) {
  EpsParams p = params();
  p.angle_sensor_offset_rad = 1.0 * kDeg;  // the sensor reads 1 deg more than the wheel's true angle
  EpsActuator eps(p, 0.0);
  EXPECT_EQ(eps.measured_swa_rad(), 1.0 * kDeg);
  eps.command(0.0, 5.0 * kDeg, true);
  (void)run(eps, 2000);
  // The EPS closes its loop on its own sensor: it reports the command, the wheel stands 1 deg short of it.
  EXPECT_NEAR(eps.swa_rad(), 4.0 * kDeg, 1e-9);
  EXPECT_NEAR(eps.measured_swa_rad(), 5.0 * kDeg, 1e-9);
}

TEST(Eps, IgnoresNonFiniteCommands) {
  EpsActuator eps(params(), 0.0);
  eps.command(0.0, 4.0 * kDeg, true);
  eps.command(0.0, std::nan(""), true);
  eps.command(0.0, INFINITY, true);
  const Trace tr = run(eps, 1000);
  EXPECT_NEAR(tr.angle.back(), 4.0 * kDeg, 1e-9);
}

}  // namespace
}  // namespace latctl::plant
