// The steering chain stages: ISO 11270 limits by speed, the inner PI angle loop with anti-windup, saturation and
// the rate limiter against the previously sent command.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "latctl/core/angle_loop.hpp"
#include "latctl/core/command_limiter.hpp"
#include "latctl/core/steering_limits.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {
namespace {

VehicleParams mkz() {
  VehicleParams p;
  p.mass_kg = 2080.0;
  p.yaw_inertia_kgm2 = 4208.0;
  p.lf_m = 1.4224;
  p.lr_m = 1.4224;
  p.cf_axle_n_per_rad = 155494.663;
  p.cr_axle_n_per_rad = 155494.663;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 470.0 * kRadPerDeg;
  p.max_swa_rate_rad_s = 490.0 * kRadPerDeg;
  return p;
}

VehicleParams rajamani() {
  VehicleParams p = mkz();
  p.mass_kg = 1573.0;
  p.yaw_inertia_kgm2 = 2873.0;
  p.lf_m = 1.1;
  p.lr_m = 1.58;
  p.cf_axle_n_per_rad = 160000.0;
  p.cr_axle_n_per_rad = 160000.0;
  p.max_swa_rad = 500.0 * kRadPerDeg;
  p.max_swa_rate_rad_s = 400.0 * kRadPerDeg;
  return p;
}

TEST(SteeringLimits, NeutralSteerCarAt20mps) {
  // MKZ is neutral (Kv = 0): swa per curvature = 16 * 2.8448 = 45.5168 m*rad. a_y 3 -> kappa 3/400 -> 0.341376 rad;
  // jerk 5 -> kappa rate 5/400 -> 0.56896 rad/s.
  const SteeringLimits l = steering_limits(mkz(), ControllerParams{}, 20.0);
  EXPECT_NEAR(l.angle_rad, 0.341376, 1e-12);
  EXPECT_NEAR(l.rate_rad_s, 0.56896, 1e-12);
}

TEST(SteeringLimits, UndersteerCarAt30mps) {
  // Rajamani: Kv = 1.7608209e-3; 16 (2.68 + 900 Kv) = 68.235821; * 3/900 = 0.2274527, * 5/900 = 0.3790879.
  const SteeringLimits l = steering_limits(rajamani(), ControllerParams{}, 30.0);
  EXPECT_NEAR(l.angle_rad, 0.22745273631840793, 1e-12);
  EXPECT_NEAR(l.rate_rad_s, 0.3790878938640132, 1e-12);
}

TEST(SteeringLimits, ActuatorCapsAtLowSpeedStandstillAndGarbageSpeed) {
  // MKZ angle limit meets the 470 deg cap at v = sqrt(45.5168 * 3 / 8.2030) = 4.08 m/s.
  for (double v : {4.0, 1.0, 0.05, 0.0, -3.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    const SteeringLimits l = steering_limits(mkz(), ControllerParams{}, v);
    EXPECT_DOUBLE_EQ(l.angle_rad, 470.0 * kRadPerDeg) << v;
  }
  // Without a usable speed only the actuator's own rate limit is known.
  for (double v : {0.05, 0.0, -3.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    EXPECT_DOUBLE_EQ(steering_limits(mkz(), ControllerParams{}, v).rate_rad_s, 490.0 * kRadPerDeg) << v;
  }
  EXPECT_LT(steering_limits(mkz(), ControllerParams{}, 4.2).angle_rad, 470.0 * kRadPerDeg);
}

TEST(SteeringLimits, LowSpeedRateIsBoundByTheFrontAxlesDirectJerk) {
  // a_y answers the front wheel at once with Cf / m per radian: j 5 -> 16 * 2080 * 5 / 155494.663 = 1.0701332 rad/s
  // at the steering wheel, whatever the speed. It is the tighter bound below sqrt(L Cf / m) = 14.58 m/s; at 10 m/s
  // the steady-state one would allow 45.5168 * 5 / 100 = 2.27584 rad/s, at 20 m/s it is the tighter (0.56896).
  for (double v : {1.0, 4.0, 10.0, 14.5}) {
    EXPECT_NEAR(steering_limits(mkz(), ControllerParams{}, v).rate_rad_s, 1.0701331916, 1e-9) << v;
  }
  EXPECT_NEAR(steering_limits(mkz(), ControllerParams{}, 14.7).rate_rad_s, 45.5168 * 5.0 / (14.7 * 14.7), 1e-9);
}

TEST(SteeringLimits, FollowTheConfiguredAccelerationAndJerk) {
  ControllerParams c;
  c.max_lateral_accel_mps2 = 1.5;
  c.max_lateral_jerk_mps3 = 2.5;
  const SteeringLimits l = steering_limits(mkz(), c, 20.0);
  EXPECT_NEAR(l.angle_rad, 0.341376 / 2.0, 1e-12);
  EXPECT_NEAR(l.rate_rad_s, 0.56896 / 2.0, 1e-12);
}

TEST(RateLimiter, MovesAtMostOneStepTowardsTheTarget) {
  EXPECT_DOUBLE_EQ(rate_limit(0.0, 1.0, 0.02), 0.02);
  EXPECT_DOUBLE_EQ(rate_limit(0.0, -1.0, 0.02), -0.02);
  EXPECT_DOUBLE_EQ(rate_limit(0.5, 0.51, 0.02), 0.51);
  EXPECT_DOUBLE_EQ(rate_limit(0.5, 0.5, 0.0), 0.5);
}

TEST(RateLimiter, HoldsRateWhenCommandReverses) {
  // Rising at the limit, then the target jumps to the other side: the command turns round at the same rate.
  const SteeringLimits lim{1.0, 2.0};
  double prev = 0.1;
  const LimitedCommand up = limit_command(0.5, prev, lim, 0.01);
  EXPECT_DOUBLE_EQ(up.swa_rad, 0.12);
  prev = up.swa_rad;
  const LimitedCommand down = limit_command(-0.5, prev, lim, 0.01);
  EXPECT_DOUBLE_EQ(down.swa_rad, 0.10);
  EXPECT_TRUE(down.rate_limited);
  EXPECT_FALSE(down.angle_limited);
}

TEST(CommandLimiter, SaturatesThenRateLimitsAgainstThePreviousCommand) {
  const SteeringLimits lim{0.5, 10.0};
  const LimitedCommand a = limit_command(1.0, 0.45, lim, 0.01);  // saturated to 0.5, step 0.1 allowed
  EXPECT_DOUBLE_EQ(a.swa_rad, 0.5);
  EXPECT_TRUE(a.angle_limited);
  EXPECT_FALSE(a.rate_limited);
  EXPECT_FALSE(a.conflict);
  const LimitedCommand b = limit_command(-1.0, 0.45, lim, 0.01);
  EXPECT_DOUBLE_EQ(b.swa_rad, 0.35);
  EXPECT_TRUE(b.angle_limited);
  EXPECT_TRUE(b.rate_limited);
}

// Whether the rate limiter acted is decided by the step asked for, |saturated - prev| > rate dt, not by whether
// prev + (saturated - prev) rounds back to saturated: it is one ulp off in most cases, and a false flag sets
// limit_active, freezes the integral action and feeds the angle loop's anti-windup the wrong sign. A command the
// limiter lets through arrives exactly.
TEST(CommandLimiter, RateLimitedOnlyWhenTheStepExceedsTheRate) {
  const SteeringLimits lim{0.5, 5.0};  // 0.05 rad per 10 ms
  // 0.01 + (1e-17 - 0.01) is 0, not 1e-17.
  const LimitedCommand one = limit_command(1e-17, 0.01, lim, 0.01);
  EXPECT_FALSE(one.rate_limited);
  EXPECT_EQ(one.swa_rad, 1e-17);
  // 10^6 random targets near zero with a small previous command: none is limited, every one arrives exactly.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> target(-1e-3, 1e-3);
  std::uniform_real_distribution<double> prev(-1e-2, 1e-2);
  int flagged = 0;
  int changed = 0;
  for (int i = 0; i < 1'000'000; ++i) {
    const double t = target(rng);
    const LimitedCommand c = limit_command(t, prev(rng), lim, 0.01);
    flagged += c.rate_limited;
    changed += c.swa_rad != t;
  }
  EXPECT_EQ(flagged, 0);
  EXPECT_EQ(changed, 0);
  // At the boundary: a step of exactly rate dt is allowed and arrives as asked; one ulp more is limited to it.
  const double step = 5.0 * 0.01;
  const LimitedCommand at = limit_command(step, 0.0, lim, 0.01);
  EXPECT_FALSE(at.rate_limited);
  EXPECT_EQ(at.swa_rad, step);
  const LimitedCommand over = limit_command(std::nextafter(step, 1.0), 0.0, lim, 0.01);
  EXPECT_TRUE(over.rate_limited);
  EXPECT_EQ(over.swa_rad, step);
  const LimitedCommand beyond = limit_command(0.2, 0.1, lim, 0.01);
  EXPECT_TRUE(beyond.rate_limited);
  EXPECT_EQ(beyond.swa_rad, 0.1 + step);
  const LimitedCommand back = limit_command(-0.2, 0.1, lim, 0.01);
  EXPECT_TRUE(back.rate_limited);
  EXPECT_EQ(back.swa_rad, 0.1 - step);
}

// A step exactly the rate allows is not limited: 4 rad/s x 0.0625 s = 0.25 rad, all three exact in binary.
TEST(CommandLimiter, AStepOfExactlyTheRateIsNotLimited) {
  const SteeringLimits lim{1.0, 4.0};
  const LimitedCommand c = limit_command(0.375, 0.125, lim, 0.0625);
  EXPECT_FALSE(c.rate_limited);
  EXPECT_EQ(c.swa_rad, 0.375);
  EXPECT_TRUE(limit_command(0.38, 0.125, lim, 0.0625).rate_limited);
}

TEST(CommandLimiter, NoTimeNoMotion) {
  const SteeringLimits lim{0.5, 10.0};
  EXPECT_DOUBLE_EQ(limit_command(0.3, 0.1, lim, 0.0).swa_rad, 0.1);
  EXPECT_DOUBLE_EQ(limit_command(0.3, 0.1, lim, -0.01).swa_rad, 0.1);
}

TEST(CommandLimiter, ReportsAConflictWhenOneStepCannotReachTheAngleLimit) {
  const SteeringLimits lim{0.5, 5.0};  // step 0.05 at dt 0.01
  const LimitedCommand c = limit_command(0.0, 0.6, lim, 0.01);
  EXPECT_DOUBLE_EQ(c.swa_rad, 0.55);
  EXPECT_TRUE(c.conflict);
  const LimitedCommand ok = limit_command(0.0, 0.55, lim, 0.01);
  EXPECT_DOUBLE_EQ(ok.swa_rad, 0.5);
  EXPECT_FALSE(ok.conflict);
  EXPECT_TRUE(limit_command(0.0, -0.6, lim, 0.01).conflict);
}

TEST(AngleLoop, ProportionalAndIntegralActOnTheAngleError) {
  AngleLoop loop;
  loop.configure(0.5, 2.0, 1.0);
  // ref 1.0, meas 0.8: u = 1.0 + 0.5 * 0.2 = 1.1; after 10 ms the integral is 2 * 0.2 * 0.01 = 0.004.
  EXPECT_DOUBLE_EQ(loop.command(1.0, 0.8), 1.1);
  loop.update(1.0, 0.8, 1.1, 1.1, 0.01);
  EXPECT_NEAR(loop.integral_rad(), 0.004, 1e-15);
  EXPECT_NEAR(loop.command(1.0, 0.8), 1.104, 1e-15);
}

TEST(AngleLoop, DoesNotWindUpWhileTheLimiterHoldsTheCommandBack) {
  AngleLoop loop;
  loop.configure(0.0, 5.0, 10.0);
  for (int i = 0; i < 100; ++i) {
    const double u = loop.command(1.0, 0.0);
    loop.update(1.0, 0.0, u, 0.3, 0.01);  // limiter passes only 0.3 of the wanted 1.0+
  }
  EXPECT_EQ(loop.integral_rad(), 0.0);
  // The error reversed: unwinding in the limited direction is allowed.
  loop.update(1.0, 1.2, 1.0, 0.3, 0.01);
  EXPECT_NEAR(loop.integral_rad(), 5.0 * -0.2 * 0.01, 1e-15);
}

TEST(AngleLoop, IntegralIsClampedAndResetOnEngage) {
  AngleLoop loop;
  loop.configure(0.0, 100.0, 0.05);
  for (int i = 0; i < 100; ++i) loop.update(1.0, 0.0, 1.0, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(loop.integral_rad(), 0.05);
  for (int i = 0; i < 100; ++i) loop.update(-1.0, 0.0, -1.0, -1.0, 0.01);
  EXPECT_DOUBLE_EQ(loop.integral_rad(), -0.05);
  loop.reset();
  EXPECT_EQ(loop.integral_rad(), 0.0);
  EXPECT_DOUBLE_EQ(loop.command(0.2, 0.2), 0.2);
}

}  // namespace
}  // namespace latctl::core
