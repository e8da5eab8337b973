// The limiter on the wire's grid (command_limiter.hpp): commands are whole quanta, the angle limit and the step per
// cycle are rounded toward the allowed side, and below one quantum per cycle a step waits until the rate covers it.
// Limits by hand, MKZ at 20 m/s: 19.5594 deg and 32.599 deg/s (tests/app/tx_guard_test.cpp has the derivation);
// the quantum is STEER_ANGLE_CMD's 0.1 deg.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/core/command_limiter.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {
namespace {

constexpr double kQ = 0.1 * kRadPerDeg;
constexpr double kDt = 0.01;
const SteeringLimits kAt20{19.5594 * kRadPerDeg, 32.599 * kRadPerDeg};
const SteeringLimits kAt40{4.8899 * kRadPerDeg, 8.1497 * kRadPerDeg};

double deg(double rad) { return rad * kDegPerRad; }

// The number of whole quanta, checked to be whole.
long quanta(double rad) {
  const double n = rad / kQ;
  EXPECT_NEAR(n, std::nearbyint(n), 1e-9) << deg(rad);
  return std::lround(n);
}

TEST(WireQuantum, TheAngleLimitIsTheLastWholeStepInsideIt) {
  const LimitedCommand c = limit_command(25.0 * kRadPerDeg, 19.5 * kRadPerDeg, kAt20, kDt, {kQ, 0.0});
  EXPECT_EQ(quanta(c.swa_rad), 195);  // 19.5, not 19.6
  EXPECT_TRUE(c.angle_limited);
  const LimitedCommand n = limit_command(-25.0 * kRadPerDeg, -19.5 * kRadPerDeg, kAt20, kDt, {kQ, 0.0});
  EXPECT_EQ(quanta(n.swa_rad), -195);
  // Without a quantum: the double-precision limit, which rounds to 19.6 on the wire.
  EXPECT_DOUBLE_EQ(limit_command(25.0 * kRadPerDeg, 19.5 * kRadPerDeg, kAt20, kDt).swa_rad, kAt20.angle_rad);
  EXPECT_NEAR(std::nearbyint(deg(kAt20.angle_rad) / 0.1) * 0.1, 19.6, 1e-12);
}

TEST(WireQuantum, TheStepPerCycleIsTheWholeStepsWithinTheRate) {
  // 32.599 deg/s * 10 ms = 0.326 deg: 3 steps.
  const LimitedCommand c = limit_command(10.0 * kRadPerDeg, 0.0, kAt20, kDt, {kQ, 0.0});
  EXPECT_EQ(quanta(c.swa_rad), 3);
  EXPECT_TRUE(c.rate_limited);
  const LimitedCommand d = limit_command(-10.0 * kRadPerDeg, 1.0 * kRadPerDeg, kAt20, kDt, {kQ, 0.0});
  EXPECT_EQ(quanta(d.swa_rad), 7);
  // Within the rate: the target rounded to the nearest step.
  const LimitedCommand e = limit_command(0.23 * kRadPerDeg, 0.0, kAt20, kDt, {kQ, 0.0});
  EXPECT_EQ(quanta(e.swa_rad), 2);
  EXPECT_FALSE(e.rate_limited);
  EXPECT_FALSE(e.angle_limited);
}

TEST(WireQuantum, BelowOneStepPerCycleTheRateHoldsOverEveryWindow) {
  // 8.1497 deg/s: 0.0815 deg per cycle. Drive towards 4 deg and check every window that starts at a change.
  double sent = 0.0;
  double held = 0.0;
  double t = 0.0;
  double last_change_t = 0.0;
  double last_change_value = 0.0;
  int changes = 0;
  for (int k = 0; k < 400; ++k) {
    t += kDt;
    const LimitedCommand c = limit_command(4.0 * kRadPerDeg, sent, kAt40, kDt, {kQ, held});
    const long step = std::labs(quanta(c.swa_rad) - quanta(sent));
    ASSERT_LE(step, 1) << k;
    if (step != 0) {
      // One step of 0.1 deg since the last change: the rate over the window covers it.
      EXPECT_GE(8.1497 * (t - last_change_t) + 1e-9, std::fabs(deg(c.swa_rad) - deg(last_change_value))) << k;
      last_change_t = t;
      last_change_value = c.swa_rad;
      ++changes;
      held = 0.0;
    } else {
      held += kDt;
    }
    sent = c.swa_rad;
  }
  // One step every second cycle (0.1 deg / 20 ms = 5 deg/s <= 8.15): 4 deg in 40 steps, then it holds.
  EXPECT_EQ(quanta(sent), 40);
  EXPECT_EQ(changes, 40);
}

// A limit that is a whole number of quanta is reached, not one quantum short: k x 0.1 deg in radians divided by the
// quantum in radians is k to within an ulp, often just below it, and the limiter's floor must still give k.
TEST(WireQuantum, ALimitOfWholeQuantaIsReachedExactly) {
  int short_by_one = 0;
  for (int k = 1; k <= 8000; ++k) {
    const SteeringLimits lim{k * 0.1 * kRadPerDeg, 1000.0 * kRadPerDeg};
    const LimitedCommand c = limit_command(1000.0 * kRadPerDeg, k * 0.1 * kRadPerDeg, lim, kDt, {kQ, 0.0});
    short_by_one += quanta(c.swa_rad) != k;
  }
  EXPECT_EQ(short_by_one, 0);
}

// Below one quantum per cycle the held time lets a step out once rate x (held + dt) covers a quantum: exactly at
// that product (binary-exact numbers: q = 0.125 rad, rate 1 rad/s, held 0.0625 s, dt 0.0625 s), not before, and
// never without time passing.
TEST(WireQuantum, AHeldCommandStepsOnceTheRateCoversOneQuantumAndNeverWithoutTime) {
  const SteeringLimits lim{10.0, 1.0};
  const double q = 0.125;
  EXPECT_EQ(limit_command(1.0, 0.0, lim, 0.0625, {q, 0.0625}).swa_rad, q);    // 1 x (0.0625 + 0.0625) = q
  EXPECT_EQ(limit_command(1.0, 0.0, lim, 0.0625, {q, 0.0624}).swa_rad, 0.0);  // just short of it
  EXPECT_EQ(limit_command(1.0, 0.0, lim, 0.0, {q, 10.0}).swa_rad, 0.0);       // no time, no motion
  EXPECT_EQ(limit_command(-1.0, 0.0, lim, 0.0625, {q, 0.0625}).swa_rad, -q);
}

// The flags at their boundaries, with binary-exact numbers (q = 0.125 rad, angle limit 1 rad = 8 quanta, rate 1 rad/s
// over 0.25 s = 2 quanta): a target exactly at the limit is not angle-limited, a move of exactly one step is not
// rate-limited, and a command exactly at the limit, on either side, is no conflict.
TEST(WireQuantum, ExactlyAtTheLimitOrExactlyOneStepNothingIsFlagged) {
  const SteeringLimits lim{1.0, 1.0};
  const WireQuantum w{0.125, 0.0};
  const LimitedCommand at = limit_command(1.0, 1.0, lim, 0.25, w);
  EXPECT_EQ(at.swa_rad, 1.0);
  EXPECT_FALSE(at.angle_limited);
  EXPECT_FALSE(at.conflict);
  const LimitedCommand beyond = limit_command(1.0 + 0.125, 1.0, lim, 0.25, w);
  EXPECT_EQ(beyond.swa_rad, 1.0);
  EXPECT_TRUE(beyond.angle_limited);
  const LimitedCommand neg = limit_command(-1.0, -1.0, lim, 0.25, w);
  EXPECT_EQ(neg.swa_rad, -1.0);
  EXPECT_FALSE(neg.angle_limited);
  EXPECT_FALSE(neg.conflict);
  const LimitedCommand step = limit_command(0.25, 0.0, lim, 0.25, w);
  EXPECT_EQ(step.swa_rad, 0.25);
  EXPECT_FALSE(step.rate_limited);
  const LimitedCommand more = limit_command(0.375, 0.0, lim, 0.25, w);
  EXPECT_EQ(more.swa_rad, 0.25);
  EXPECT_TRUE(more.rate_limited);
}

TEST(WireQuantum, QuantizeTowardZeroNeverGrows) {
  EXPECT_EQ(quanta(quantize_toward_zero(6.69 * kRadPerDeg, kQ)), 66);
  EXPECT_EQ(quanta(quantize_toward_zero(-6.69 * kRadPerDeg, kQ)), -66);
  EXPECT_EQ(quanta(quantize_toward_zero(19.5 * kRadPerDeg, kQ)), 195);  // already whole: unchanged
  EXPECT_DOUBLE_EQ(quantize_toward_zero(0.123, 0.0), 0.123);
}

TEST(WireQuantum, NonFiniteTargetsStayNonFinite) {
  EXPECT_TRUE(std::isnan(limit_command(NAN, 0.0, kAt20, kDt, {kQ, 0.0}).swa_rad));
}

// The conflict on the grid: a previous command beyond the angle limit (the limit shrank as the car sped up) that one
// step cannot bring back inside. At 40 m/s the limit is 48 whole quanta (4.8899 deg) and one step 0.081497 deg per
// cycle rounds down to 0 quanta, so the held-time rule gives 1 quantum when held_s + dt covers it (0.0123 s): from
// +60 quanta toward 0 the command is 59 quanta, still outside, on either side; from 49 it is 48, inside.
TEST(WireQuantum, ACommandOneStepCannotBringInsideTheAngleLimitIsAConflict) {
  const WireQuantum held{kQ, 0.02};
  const LimitedCommand pos = limit_command(0.0, 60 * kQ, kAt40, kDt, held);
  EXPECT_EQ(quanta(pos.swa_rad), 59);
  EXPECT_TRUE(pos.rate_limited);
  EXPECT_TRUE(pos.conflict);
  const LimitedCommand neg = limit_command(0.0, -60 * kQ, kAt40, kDt, held);
  EXPECT_EQ(quanta(neg.swa_rad), -59);
  EXPECT_TRUE(neg.conflict);
  const LimitedCommand back = limit_command(0.0, 49 * kQ, kAt40, kDt, held);
  EXPECT_EQ(quanta(back.swa_rad), 48);
  EXPECT_FALSE(back.conflict);
}

}  // namespace
}  // namespace latctl::core
