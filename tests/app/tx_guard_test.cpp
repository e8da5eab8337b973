// The TX guard: its own limits against the golden table (tests/data/steering_limits_golden.csv, made from the
// single-track model by a script that shares no code with it); every rule on hand-made frames, each replacement
// decoded by hand (request off, the last safe angle, the next counter, a right CRC); and the whole firmware cycle
// at 20 m/s driven into saturation, where every frame on the bus keeps the angle and rate limits as decoded.
// Hand calculation for the MKZ at 20 m/s (lf = lr, Cf = Cr: no understeer gradient, L = 2.8448 m, ratio 16, ISO
// a = 3 m/s^2, j = 5 m/s^3): angle = 16 * 3 / 400 * 2.8448 rad = 19.5594 deg, rate = 16 * 5 / 400 * 2.8448 rad/s
// = 32.599 deg/s (the direct term, 16 * 2080 * 5 / 155494.663 rad/s = 61.3 deg/s, is larger). At 40 m/s the rate
// is 8.1497 deg/s: less than one 0.1 deg step per 10 ms cycle.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <span>

#include "hand_frames.hpp"
#include "latctl/app/fw_cycle.hpp"
#include "latctl/app/tx_guard.hpp"
#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/dbc/latctl_messages.hpp"
#include "scripted_car.hpp"
#include "support/limits_golden.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace core = latctl::core;
namespace hf = latctl::apptest;
namespace msg = latctl::dbc::latctl_if;
using app::TxGuardReason;

namespace {

constexpr double kAngle20_deg = 16.0 * 3.0 / 400.0 * 2.8448 * 180.0 / M_PI;    // 19.5594
constexpr double kRate20_deg_s = 16.0 * 5.0 / 400.0 * 2.8448 * 180.0 / M_PI;   // 32.599
constexpr double kRate40_deg_s = 16.0 * 5.0 / 1600.0 * 2.8448 * 180.0 / M_PI;  // 8.1497
constexpr std::int64_t kPeriod = 10'000'000;

latctl::config::VehicleFile mkz_file() {
  return latctl::config::load_vehicle_file(latctl::test::vehicle_config("lincoln_mkz").string());
}

TEST(TxGuardLimits, AgreeWithTheGoldenTable) {
  std::size_t rows = 0;
  for (const auto& row : latctl::test::read_limits_golden()) {
    const auto file = latctl::config::load_vehicle_file((latctl::test::source_dir() / row.vehicle_file).string());
    core::ControllerParams p;
    p.max_lateral_accel_mps2 = row.max_lateral_accel_mps2;
    p.max_lateral_jerk_mps3 = row.max_lateral_jerk_mps3;
    const app::WireLimits w = app::wire_limits(app::guard_limits(file.vehicle, p), row.speed_mps);
    EXPECT_TRUE(latctl::test::limits_agree(w.angle_deg, row.angle_limit_deg))
        << row.vehicle << " at " << row.speed_mps << ": " << w.angle_deg << " vs " << row.angle_limit_deg;
    EXPECT_TRUE(latctl::test::limits_agree(w.rate_deg_s, row.rate_limit_deg_s))
        << row.vehicle << " at " << row.speed_mps << ": " << w.rate_deg_s << " vs " << row.rate_limit_deg_s;
    ++rows;
  }
  EXPECT_GT(rows, 100u);
  const app::WireLimits at20 = app::wire_limits(app::guard_limits(mkz_file().vehicle, {}), 20.0);
  EXPECT_NEAR(at20.angle_deg, kAngle20_deg, 1e-9);
  EXPECT_NEAR(at20.rate_deg_s, kRate20_deg_s, 1e-9);
}

// A guard on the MKZ's limits and frames made with the generated encoder.
class Guard : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(guard.configure(app::latctl_steering_command(), app::guard_limits(mkz_file().vehicle, {})),
              app::TxGuardConfigStatus::kOk);
    EXPECT_DOUBLE_EQ(guard.quantum_deg(), 0.1);  // the STEER_ANGLE_CMD factor
    in.speed_mps = 20.0;
    in.speed_health = core::Health::kFresh;
    in.eps_health = core::Health::kFresh;
    out.mode = core::Mode::kActive;
  }

  latctl::hal::CanFrame frame(bool request, double angle_deg, std::uint8_t counter) {
    latctl::hal::CanFrame f;
    f.id = msg::SteeringCommand::kId;
    f.len = msg::SteeringCommand::kLength;
    f.timestamp_ns = t_ns;
    msg::SteeringCommand m;
    m.steer_request = request;
    m.steer_angle_cmd_deg = angle_deg;
    EXPECT_TRUE(msg::encode(m, counter, std::span<std::uint8_t>(f.data.data(), f.len)).ok());
    return f;
  }

  // One cycle: a frame with the next counter, 10 ms after the last; returns the reason and the frame as sent.
  TxGuardReason send(bool request, double angle_deg, hf::Command* sent = nullptr, int counter_skip = 0) {
    latctl::hal::CanFrame f = frame(request, angle_deg, static_cast<std::uint8_t>((counter + counter_skip) % 16));
    counter = static_cast<std::uint8_t>((counter + 1 + counter_skip) % 16);
    const TxGuardReason r = guard.check(f, out, in);
    if (sent) *sent = hf::read_command(f);
    t_ns += kPeriod;
    return r;
  }

  app::TxGuard guard;
  core::Inputs in;
  core::Outputs out;
  std::int64_t t_ns = 1'000'000'000;
  std::uint8_t counter = 0;
};

TEST_F(Guard, TheAngleLimitHoldsOnTheWireValue) {
  in.swa_meas_deg = 19.5;
  EXPECT_EQ(send(true, 19.5), TxGuardReason::kNone);  // 195 steps: inside 19.5594
  hf::Command c;
  EXPECT_EQ(send(true, 19.6, &c), TxGuardReason::kAngle);  // the value measured on the wire before the fix
  EXPECT_FALSE(c.request);
  EXPECT_TRUE(c.crc_ok);
  EXPECT_NEAR(c.angle_deg, 19.5, 1e-9);  // the last safe angle
  EXPECT_EQ(c.counter, 1);
  EXPECT_EQ(guard.stats().by_reason[static_cast<std::size_t>(TxGuardReason::kAngle)], 1u);
  EXPECT_EQ(guard.stats().interventions, 1u);
  EXPECT_EQ(guard.stats().frames, 2u);
  EXPECT_TRUE(guard.stats().replaced_last);
  // Without a fresh speed the guard keeps the last one it saw (20 m/s), it does not fall back to the caps.
  in.speed_health = core::Health::kStale;
  in.speed_mps = 5.0;
  EXPECT_EQ(send(true, 19.6), TxGuardReason::kAngle);
}

TEST_F(Guard, TheRateLimitHoldsOnTheWireValues) {
  in.swa_meas_deg = 0.0;
  EXPECT_EQ(send(true, 0.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 0.3), TxGuardReason::kNone);  // 30 deg/s <= 32.6
  hf::Command c;
  EXPECT_EQ(send(true, 0.7, &c), TxGuardReason::kRate);  // 0.4 deg in 10 ms: 40 deg/s
  EXPECT_FALSE(c.request);
  EXPECT_NEAR(c.angle_deg, 0.3, 1e-9);
  // The next frame requests again: judged as a new engagement, from the measured angle (0.3 + one rate step).
  in.swa_meas_deg = 0.3;
  EXPECT_EQ(send(true, 0.6), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 0.9), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 0.5), TxGuardReason::kRate);  // 0.4 deg back
  EXPECT_EQ(guard.stats().by_reason[static_cast<std::size_t>(TxGuardReason::kRate)], 2u);
}

// Limits that are whole wire quanta (19.5 deg, 30 deg/s = 0.3 deg per 10 ms; below 0.1 m/s only the actuator's
// caps apply): a command exactly at either limit passes, though its decoded value may be an ulp above it; the
// rate's slack (1e-6 relative) takes a frame stamped 5 ns early (5e-7) but not one 100 ns early (1e-5).
class GuardAtTheLimit : public Guard {
 protected:
  void SetUp() override {
    Guard::SetUp();
    app::TxGuardLimits l = app::guard_limits(mkz_file().vehicle, {});
    l.max_swa_deg = 19.5;
    l.max_swa_rate_deg_s = 30.0;
    ASSERT_EQ(guard.configure(app::latctl_steering_command(), l), app::TxGuardConfigStatus::kOk);
    in.speed_mps = 0.05;
    in.swa_meas_deg = 0.0;
  }
};

TEST_F(GuardAtTheLimit, ACommandExactlyAtTheAngleLimitPasses) {
  in.swa_meas_deg = 19.5;
  EXPECT_EQ(send(true, 19.5), TxGuardReason::kNone);
  EXPECT_EQ(send(true, -19.5), TxGuardReason::kRate);  // 39 deg in a cycle; the angle itself is allowed
  in.swa_meas_deg = -19.5;
  EXPECT_EQ(send(true, -19.5), TxGuardReason::kNone);
  in.swa_meas_deg = 19.6;
  EXPECT_EQ(send(true, 19.6), TxGuardReason::kAngle);
}

TEST_F(GuardAtTheLimit, AStepExactlyAtTheRateLimitPassesWithinTheStampSlack) {
  EXPECT_EQ(send(true, 0.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 0.3), TxGuardReason::kNone);  // 0.3 deg in exactly 10 ms
  t_ns -= 5;                                         // the next frame 5 ns early: 5e-7 over the rate
  EXPECT_EQ(send(true, 0.6), TxGuardReason::kNone);
  t_ns -= 100;  // 100 ns early: 1e-5 over the rate, beyond the slack
  EXPECT_EQ(send(true, 0.9), TxGuardReason::kRate);
}

// Below one quantum per cycle (a 5 deg/s cap: 0.05 deg per 10 ms), one quantum once the angle has stood exactly
// long enough for the rate to cover it: 20 ms, when rate x time equals the 0.1 deg step.
TEST_F(GuardAtTheLimit, OneQuantumPassesOnceTheAngleHasStoodExactlyLongEnough) {
  app::TxGuardLimits l = app::guard_limits(mkz_file().vehicle, {});
  l.max_swa_deg = 19.5;
  l.max_swa_rate_deg_s = 5.0;
  ASSERT_EQ(guard.configure(app::latctl_steering_command(), l), app::TxGuardConfigStatus::kOk);
  EXPECT_EQ(send(true, 0.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 0.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 0.1), TxGuardReason::kNone);  // stood 20 ms: 5 deg/s x 0.02 s = 0.1 deg
  EXPECT_EQ(send(true, 0.2), TxGuardReason::kRate);  // stood 10 ms: 0.05 deg is not a quantum
}

// The first requesting frame of a fresh guard (no previous frame, so no time for a rate step) may start two quanta
// from the measured angle, exactly: 0.2 deg passes, 0.3 deg does not.
TEST_F(GuardAtTheLimit, AFirstFrameExactlyTwoQuantaFromTheWheelPasses) {
  EXPECT_EQ(send(true, 0.2), TxGuardReason::kNone);
  app::TxGuard fresh;
  ASSERT_EQ(fresh.configure(app::latctl_steering_command(), app::guard_limits(mkz_file().vehicle, {})),
            app::TxGuardConfigStatus::kOk);
  latctl::hal::CanFrame f = frame(true, 0.3, 0);
  EXPECT_EQ(fresh.check(f, out, in), TxGuardReason::kRate);
}

// A fresh speed of exactly 0 m/s is a speed like any other: below 0.1 m/s the actuator's caps apply, so an angle
// beyond the 20 m/s limit (19.5594 deg) passes at standstill.
TEST_F(Guard, AStandstillSpeedIsTakenAndGivesTheActuatorCaps) {
  in.swa_meas_deg = 19.5;
  EXPECT_EQ(send(true, 19.5), TxGuardReason::kNone);
  in.speed_mps = 0.0;
  EXPECT_EQ(send(true, 19.6), TxGuardReason::kNone);
}

TEST_F(Guard, BelowOneStepPerCycleOneStepWaitsUntilTheRateCoversIt) {
  in.speed_mps = 40.0;    // 8.1497 deg/s: 0.0815 deg per cycle
  in.swa_meas_deg = 2.0;  // (the angle limit at 40 m/s is 4.89 deg)
  EXPECT_EQ(send(true, 2.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 2.1), TxGuardReason::kRate);  // 0.1 deg after 10 ms: 10 deg/s
  // Replaced by a release at 2.0; engage again and hold.
  EXPECT_EQ(send(true, 2.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 2.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 2.1), TxGuardReason::kNone);  // 2.0 stood 40 ms: 8.15 * 0.04 = 0.33 deg >= 0.1
  EXPECT_EQ(send(true, 2.2), TxGuardReason::kRate);  // changed 10 ms ago
  EXPECT_GT(kRate40_deg_s * 0.02, 0.1);
  EXPECT_LT(kRate40_deg_s * 0.01, 0.1);
}

TEST_F(Guard, RequestOnlyInActiveOrRampOutAndNeverWithALatchedFault) {
  in.swa_meas_deg = 1.0;
  out.mode = core::Mode::kStandby;
  hf::Command c;
  EXPECT_EQ(send(true, 1.0, &c), TxGuardReason::kRequestMode);
  EXPECT_FALSE(c.request);
  EXPECT_EQ(send(false, 1.0), TxGuardReason::kNone);  // a release is always allowed
  out.mode = core::Mode::kOff;
  EXPECT_EQ(send(true, 1.0), TxGuardReason::kRequestMode);
  out.mode = core::Mode::kRampOut;
  EXPECT_EQ(send(true, 1.0), TxGuardReason::kNone);
  out.mode = core::Mode::kFault;
  EXPECT_EQ(send(true, 1.0), TxGuardReason::kRequestFault);
  out.mode = core::Mode::kActive;
  out.fault_bits = core::fault_bit::fault_latched;
  EXPECT_EQ(send(true, 1.0), TxGuardReason::kRequestFault);
  EXPECT_EQ(guard.stats().last_reason, TxGuardReason::kRequestFault);
  EXPECT_EQ(guard.stats().interventions, 4u);
}

TEST_F(Guard, CounterAndChecksumMustBeConsistent) {
  EXPECT_EQ(send(false, 0.0), TxGuardReason::kNone);
  hf::Command c;
  EXPECT_EQ(send(false, 0.0, &c, 1), TxGuardReason::kCounter);  // a counter that jumps by 2
  EXPECT_EQ(c.counter, 1);                                      // the replacement carries the expected one
  EXPECT_TRUE(c.crc_ok);
  latctl::hal::CanFrame f = frame(false, 0.0, 2);
  f.data[0] ^= 0x01;
  EXPECT_EQ(guard.check(f, out, in), TxGuardReason::kChecksum);
  c = hf::read_command(f);
  EXPECT_TRUE(c.crc_ok);
  EXPECT_EQ(c.counter, 2);
  EXPECT_EQ(guard.stats().by_reason[static_cast<std::size_t>(TxGuardReason::kCounter)], 1u);
  EXPECT_EQ(guard.stats().by_reason[static_cast<std::size_t>(TxGuardReason::kChecksum)], 1u);
}

TEST_F(Guard, AnEngagementFarFromTheMeasuredWheelIsRefused) {
  in.swa_meas_deg = 0.0;
  EXPECT_EQ(send(false, 0.0), TxGuardReason::kNone);
  EXPECT_EQ(send(true, 100.0), TxGuardReason::kAngle);  // panda's +100 deg: beyond the angle limit first
  EXPECT_EQ(send(true, 10.0), TxGuardReason::kRate);    // inside it, but 10 deg from the wheel in one cycle
  in.eps_health = core::Health::kStale;
  EXPECT_EQ(send(true, 0.0), TxGuardReason::kRate);  // no measured angle to start from
}

TEST_F(Guard, BadConfigurationIsRefused) {
  app::TxGuard g;
  app::TxGuardLimits l = app::guard_limits(mkz_file().vehicle, {});
  EXPECT_EQ(g.configure({}, l), app::TxGuardConfigStatus::kBadMessage);
  app::TxGuardMessage no_e2e{&msg::LatctlStatus::kDesc, 0, 1};
  EXPECT_EQ(g.configure(no_e2e, l), app::TxGuardConfigStatus::kBadMessage);
  app::TxGuardMessage bad_index = app::latctl_steering_command();
  bad_index.angle_signal = 9;
  EXPECT_EQ(g.configure(bad_index, l), app::TxGuardConfigStatus::kBadMessage);
  // A signal index one past the message's last signal, for the request and for the angle.
  app::TxGuardMessage past = app::latctl_steering_command();
  past.request_signal = past.desc->signals.size();
  EXPECT_EQ(g.configure(past, l), app::TxGuardConfigStatus::kBadMessage);
  past = app::latctl_steering_command();
  past.angle_signal = past.desc->signals.size();
  EXPECT_EQ(g.configure(past, l), app::TxGuardConfigStatus::kBadMessage);
  ASSERT_EQ(g.configure(app::latctl_steering_command(), l), app::TxGuardConfigStatus::kOk);
  // Every limit must be finite and above zero: 0, a negative value, infinity and NaN are each refused.
  for (double app::TxGuardLimits::*field :
       {&app::TxGuardLimits::mass_kg, &app::TxGuardLimits::lf_m, &app::TxGuardLimits::steering_ratio,
        &app::TxGuardLimits::max_lateral_jerk_mps3}) {
    for (double bad : {0.0, -1.0, static_cast<double>(INFINITY), static_cast<double>(NAN)}) {
      app::TxGuardLimits b = l;
      b.*field = bad;
      EXPECT_EQ(g.configure(app::latctl_steering_command(), b), app::TxGuardConfigStatus::kBadLimits) << bad;
    }
  }
  l.max_lateral_jerk_mps3 = NAN;
  EXPECT_EQ(g.configure(app::latctl_steering_command(), l), app::TxGuardConfigStatus::kBadLimits);
  // Unconfigured: judges nothing.
  latctl::hal::CanFrame f{};
  EXPECT_EQ(g.check(f, core::Outputs{}, core::Inputs{}), TxGuardReason::kNone);
  EXPECT_STREQ(app::to_string(TxGuardReason::kRequestFault), "request_fault");
  EXPECT_STREQ(app::to_string(TxGuardReason::kNone), "none");
}

// The firmware cycle on the memory bus at 20 m/s, 1.2 m left of the lane centre: the command runs into both
// limits. Every STEERING_COMMAND on the bus, decoded by hand, keeps them: before the limiter worked on the wire's
// grid, |angle| reached 19.60 deg and single steps 0.4 deg.
TEST(TxGuardCycle, TheLimitsHoldOnTheWireWhileSaturatedAndTheGuardHasNothingToDo) {
  const auto file = mkz_file();
  auto table = std::make_unique<core::GainTable>();
  ASSERT_EQ(latctl::builtin_gains::load(*table), core::GainTable::Status::kOk);
  auto fw = std::make_unique<app::FwCycle>();
  ASSERT_TRUE(fw->configure(file.vehicle, core::ControllerParams{}, *table).ok());
  EXPECT_NEAR(fw->controller().command_quantum_rad(), 0.1 * M_PI / 180.0, 1e-15);
  latctl::hal::ManualClock clock{1'000'000'000};
  latctl::hal::MemoryBus bus{"test", clock};
  auto endpoint = bus.connect("fw");
  ASSERT_TRUE(endpoint->open());
  ASSERT_TRUE(endpoint->activate());
  hf::ScriptedCar car(bus);
  car.state.left_c0_m = 3.0;  // lines at +3.0 / -0.6 m: the centre is 1.2 m left of the car, steer left
  car.state.right_c0_m = -0.6;
  fw->start(clock.now_ns());
  double max_abs = 0.0;
  double max_step = 0.0;
  bool have_prev = false;
  double prev = 0.0;
  int requesting = 0;
  for (int i = 0; i < 400; ++i) {
    car.clear_received();
    car.send_tick(static_cast<std::uint64_t>(i));
    clock.advance_ns(1'000'000);
    fw->run(*endpoint, clock.now_ns(), {}, 0);
    car.collect();
    clock.advance_ns(kPeriod - 1'000'000);
    ASSERT_EQ(car.received().size(), 3u);
    const hf::Command c = hf::read_command(car.received()[0]);
    ASSERT_TRUE(c.crc_ok);
    if (c.request) {
      ++requesting;
      max_abs = std::max(max_abs, std::fabs(c.angle_deg));
      if (have_prev) max_step = std::max(max_step, std::fabs(c.angle_deg - prev));
      prev = c.angle_deg;
      have_prev = true;
    } else {
      have_prev = false;
    }
  }
  EXPECT_GT(requesting, 300);
  EXPECT_LE(max_abs, kAngle20_deg);
  EXPECT_NEAR(max_abs, 19.5, 1e-9);           // it did saturate, on the last whole step inside the limit
  EXPECT_LE(max_step, kRate20_deg_s * 0.01);  // 0.326 deg
  EXPECT_NEAR(max_step, 0.3, 1e-9);           // and it did run into the rate limit
  EXPECT_EQ(fw->tx_guard().stats().interventions, 0u);
  EXPECT_EQ(fw->tx_guard().stats().frames, 400u);
}

}  // namespace
