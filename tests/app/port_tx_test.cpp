// A car port's command side: the torque inner loop's limits worked by hand (Toyota's 1500 / +15 / -25 / 350), the
// angle stage on the shipped toyota_tss2 port (STEERING_LTA at 50 Hz, Toyota's angle-rate table interpolated by
// hand), every frame decoded by hand (bit positions from opendbc's DBC, Toyota's sum computed here), and the port's
// TX guard replacing frames that break a rule. The Toyota ports read opendbc's DBCs from the shared CAN data.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "latctl/app/port_file.hpp"
#include "latctl/app/port_tx.hpp"
#include "latctl/app/port_tx_guard.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/core/torque_loop.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace core = latctl::core;
namespace fs = std::filesystem;
using app::TxGuardReason;

namespace {

core::TorqueLoopParams toyota_torque() {
  core::TorqueLoopParams p;
  p.kp_per_deg = 40.0;
  p.ki_per_deg_s = 20.0;
  p.kd_per_deg_s = 0.0;
  p.integral_max = 500.0;
  p.max = 1500.0;
  p.rate_up_per_frame = 15.0;
  p.rate_down_per_frame = 25.0;
  p.max_error_to_measured = 350.0;
  return p;
}

core::TorqueLoopInput want(double error_deg, double meas = 0.0) {
  core::TorqueLoopInput in;
  in.request = true;
  in.swa_cmd_deg = error_deg;
  in.eps_torque_meas = meas;
  in.dt_s = 0.01;
  return in;
}

TEST(TorqueLoop, TheWindowIsTheCarsRulesWorkedByHand) {
  const core::TorqueLoopParams p = toyota_torque();
  // last 100, the motor at 0: up to 115, down to 75 (the measured rule allows +-350).
  auto w = core::torque_window(p, 100.0, 0.0);
  EXPECT_EQ(w.hi, 115.0);
  EXPECT_EQ(w.lo, 75.0);
  // last 0: +-15 either way.
  w = core::torque_window(p, 0.0, 0.0);
  EXPECT_EQ(w.hi, 15.0);
  EXPECT_EQ(w.lo, -15.0);
  // last 10: through zero at most 15 beyond it.
  w = core::torque_window(p, 10.0, 0.0);
  EXPECT_EQ(w.lo, -15.0);
  // last 350 with the motor at 0: no higher than 350 (0 + 350), no faster down than 325.
  w = core::torque_window(p, 350.0, 0.0);
  EXPECT_EQ(w.hi, 350.0);
  EXPECT_EQ(w.lo, 325.0);
  // last 500 and the motor at 0: beyond the measured window, it comes down at the down rate: exactly 475.
  w = core::torque_window(p, 500.0, 0.0);
  EXPECT_EQ(w.hi, 475.0);
  EXPECT_EQ(w.lo, 475.0);
  // the motor at 1400: the command may reach the maximum, never beyond.
  w = core::torque_window(p, 1495.0, 1400.0);
  EXPECT_EQ(w.hi, 1500.0);
  // negative side, mirrored: last -100 -> [-115, -75].
  w = core::torque_window(p, -100.0, 0.0);
  EXPECT_EQ(w.lo, -115.0);
  EXPECT_EQ(w.hi, -75.0);
}

TEST(TorqueLoop, ClimbsAtTheUpRateToTheMeasuredLimitAndDoesNotWindUp) {
  core::TorqueLoop loop;
  ASSERT_TRUE(loop.configure(toyota_torque()));
  // A 20 deg error asks for 800 + the integral; the motor reports 0: 15, 30, ... 345, then 350 and no higher.
  for (int k = 1; k <= 23; ++k) {
    const auto o = loop.step(want(20.0));
    ASSERT_EQ(o.command, 15.0 * k) << k;
    EXPECT_TRUE(o.limited);
  }
  auto o = loop.step(want(20.0));
  EXPECT_EQ(o.command, 350.0);
  EXPECT_TRUE(o.measured_limited);
  // Held at the limit in the direction the error pushes: the integral does not grow (conditional integration).
  const double held = loop.integral();
  for (int k = 0; k < 500; ++k) o = loop.step(want(20.0));
  EXPECT_EQ(o.command, 350.0);
  EXPECT_EQ(loop.integral(), held);
  // The error reverses: down at 25 per frame to 0, then at most 15 beyond zero, then -15 per frame.
  o = loop.step(want(-20.0));
  EXPECT_EQ(o.command, 325.0);
  for (int k = 0; k < 13; ++k) o = loop.step(want(-20.0));
  EXPECT_EQ(o.command, 0.0);  // 350 - 14 * 25
  o = loop.step(want(-20.0));
  EXPECT_EQ(o.command, -15.0);
  o = loop.step(want(-20.0));
  EXPECT_EQ(o.command, -30.0);
}

TEST(TorqueLoop, NoRequestMeansNoTorqueAndAFreshStart) {
  core::TorqueLoop loop;
  ASSERT_TRUE(loop.configure(toyota_torque()));
  for (int k = 0; k < 10; ++k) (void)loop.step(want(5.0));
  EXPECT_GT(loop.last_command(), 0.0);
  core::TorqueLoopInput off = want(5.0);
  off.request = false;
  EXPECT_EQ(loop.step(off).command, 0.0);
  EXPECT_EQ(loop.integral(), 0.0);
  EXPECT_EQ(loop.step(want(5.0)).command, 15.0);  // from 0 again, at the up rate
  core::TorqueLoopInput bad = want(5.0);
  bad.swa_meas_deg = std::nan("");
  EXPECT_EQ(loop.step(bad).command, 0.0);
}

TEST(TorqueLoop, SmallCommandsFollowTheLawInWholeUnits) {
  core::TorqueLoopParams p = toyota_torque();
  p.ki_per_deg_s = 0.0;
  p.kd_per_deg_s = 2.0;
  core::TorqueLoop loop;
  ASSERT_TRUE(loop.configure(p));
  core::TorqueLoopInput in = want(0.2);  // 40 * 0.2 = 8, less 2 * 1.3 deg/s = 5.4 -> 5
  in.swa_rate_meas_deg_s = 1.3;
  const auto o = loop.step(in);
  EXPECT_EQ(o.command, 5.0);
  EXPECT_DOUBLE_EQ(o.unlimited, 5.4);
  EXPECT_FALSE(o.limited);
}

TEST(TorqueLoop, RefusesParametersItCannotHonour) {
  core::TorqueLoop loop;
  core::TorqueLoopParams p = toyota_torque();
  p.rate_up_per_frame = 0.0;
  EXPECT_FALSE(loop.configure(p));
  p = toyota_torque();
  p.max_error_to_measured = 2000.0;
  EXPECT_FALSE(loop.configure(p));
  p = toyota_torque();
  p.kp_per_deg = std::nan("");
  EXPECT_FALSE(loop.configure(p));
  EXPECT_EQ(loop.step(want(10.0)).command, 0.0);  // unconfigured: nothing
}

// The shipped Toyota ports, on opendbc's DBCs from the shared CAN data.
class ToyotaTx : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = latctl::test::can_data_dir();
    if (!data) GTEST_SKIP() << latctl::test::can_data_missing_message();
    ASSERT_EQ(::setenv("LATCTL_DBC_PATH", (*data / "opendbc").c_str(), 1), 0);
  }
  static app::Port load(const char* name) {
    return app::load_port_file(
               (latctl::test::source_dir() / "firmware/config/ports" / (std::string(name) + ".toml")).string())
        .port;
  }
};

// Toyota's checksum (opendbc): id high + id low + length + every payload byte but the last, low byte.
unsigned toyota_sum(const latctl::hal::CanFrame& f) {
  unsigned sum = (f.id >> 8) + (f.id & 0xFFU) + f.len;
  for (std::size_t i = 0; i + 1 < f.len; ++i) sum += f.data[i];
  return sum & 0xFFU;
}

// STEERING_LTA by hand (opendbc, Motorola bit numbering): STEER_REQUEST 0|1 (byte 0 bit 0), COUNTER 6|6 (byte 0
// bits 6..1), SETME_X1 7|1, STEER_ANGLE_CMD 15|16 signed (bytes 1-2) x 0.0573, STEER_REQUEST_2 25|1 (byte 3 bit 1),
// SETME_X3 29|2 (byte 3 bits 5..4), PERCENTAGE byte 4, TORQUE_WIND_DOWN byte 5.
struct Lta {
  bool request = false, request2 = false;
  unsigned counter = 0, setme_x1 = 0, setme_x3 = 0, percentage = 0, wind_down = 0;
  double angle_deg = 0.0;
};
Lta decode_lta(const latctl::hal::CanFrame& f) {
  Lta l;
  l.request = (f.data[0] & 1U) != 0;
  l.counter = (f.data[0] >> 1) & 0x3FU;
  l.setme_x1 = f.data[0] >> 7;
  l.angle_deg = static_cast<std::int16_t>(static_cast<std::uint16_t>((f.data[1] << 8) | f.data[2])) * 0.0573;
  l.request2 = ((f.data[3] >> 1) & 1U) != 0;
  l.setme_x3 = (f.data[3] >> 4) & 3U;
  l.percentage = f.data[4];
  l.wind_down = f.data[5];
  return l;
}

core::Inputs at_speed(double v, double swa_deg) {
  core::Inputs in;
  in.speed_mps = v;
  in.speed_health = core::Health::kFresh;
  in.swa_meas_deg = swa_deg;
  in.eps_health = core::Health::kFresh;
  return in;
}

core::Outputs steering(double swa_deg) {
  core::Outputs o;
  o.mode = core::Mode::kActive;
  o.steer_request = true;
  o.swa_cmd_deg = swa_deg;
  return o;
}

TEST_F(ToyotaTx, TheLtaStageKeepsToyotasAngleRatesFrameByFrame) {
  const app::Port port = load("toyota_tss2");
  app::PortTxStage stage;
  ASSERT_EQ(stage.configure(port, 10'000'000), app::PortTxConfigStatus::kOk);
  EXPECT_EQ(stage.cycles_per_frame(), 2U);  // 50 Hz on a 100 Hz loop
  app::PortTxGuard guard;
  ASSERT_TRUE(guard.configure(port));
  // 15 m/s: halfway between the breakpoints 5 and 25 m/s: up 0.225 deg per frame, down 0.31.
  const double up = 0.225;
  const double down = 0.31;
  const core::Inputs in = at_speed(15.0, 1.0);
  latctl::hal::CanFrame f;
  double last = 0.0;
  unsigned frames = 0;
  for (int cycle = 0; cycle < 400; ++cycle) {
    const double target = cycle < 200 ? 10.0 : -2.0;
    const bool due = stage.step(steering(target), in, {}, cycle * 10'000'000LL, f);
    ASSERT_EQ(due, cycle % 2 == 0) << cycle;
    if (!due) continue;
    ASSERT_EQ(guard.check(f, steering(target), in, {}), TxGuardReason::kNone) << cycle;
    ASSERT_EQ(f.id, 0x191U);
    ASSERT_EQ(f.len, 8U);
    EXPECT_EQ(f.data[7], toyota_sum(f));
    const Lta l = decode_lta(f);
    EXPECT_EQ(l.counter, frames % 64);
    EXPECT_TRUE(l.request && l.request2);
    EXPECT_EQ(l.setme_x1, 1U);
    EXPECT_EQ(l.setme_x3, 3U);
    EXPECT_EQ(l.percentage, 100U);
    EXPECT_EQ(l.wind_down, 100U);
    const double q = l.angle_deg / 0.0573;
    EXPECT_NEAR(q, std::nearbyint(q), 1e-9);  // whole quanta
    // The first frame starts from the measured 1 deg; later ones move by the car's rate.
    const double from = frames == 0 ? 1.0 : last;
    const bool growing = std::fabs(l.angle_deg) > std::fabs(from) && l.angle_deg * from >= 0.0;
    EXPECT_LE(std::fabs(l.angle_deg - from), (growing ? up : down) + (frames == 0 ? 0.0573 : 1e-9)) << frames;
    if (frames == 99) {
      EXPECT_NEAR(l.angle_deg, 10.0, 0.0573);  // 9 deg at 0.225 per frame: 40 frames
    }
    if (frames == 199) {
      EXPECT_NEAR(l.angle_deg, -2.0, 0.0573);  // 12 deg at 0.31: 39 frames
    }
    last = l.angle_deg;
    ++frames;
  }
  EXPECT_EQ(frames, 200U);
  EXPECT_EQ(guard.stats().interventions, 0U);
  // Released: no request, the measured angle, TORQUE_WIND_DOWN 0.
  stage.release(at_speed(15.0, -3.0), 4'000'000'000LL, f);
  const Lta r = decode_lta(f);
  EXPECT_FALSE(r.request || r.request2);
  EXPECT_NEAR(r.angle_deg, -3.0, 0.0573 / 2 + 1e-9);
  EXPECT_EQ(r.wind_down, 0U);
}

TEST_F(ToyotaTx, TheLtaStageNeverExceedsTheMaximumAngle) {
  const app::Port port = load("toyota_tss2");
  app::PortTxStage stage;
  ASSERT_EQ(stage.configure(port, 10'000'000), app::PortTxConfigStatus::kOk);
  latctl::hal::CanFrame f;
  double max_seen = 0.0;
  for (int cycle = 0; cycle < 4000; ++cycle) {
    if (stage.step(steering(200.0), at_speed(2.0, 0.0), {}, cycle * 10'000'000LL, f))
      max_seen = std::fmax(max_seen, decode_lta(f).angle_deg);
  }
  EXPECT_LE(max_seen, 94.9461);
  EXPECT_GT(max_seen, 94.9461 - 0.0573);
}

TEST_F(ToyotaTx, ThePortGuardReplacesFramesThatBreakTheCarsRules) {
  const app::Port port = load("toyota_tss2");
  app::PortTxStage stage;
  ASSERT_EQ(stage.configure(port, 20'000'000), app::PortTxConfigStatus::kOk);
  app::PortTxGuard guard;
  ASSERT_TRUE(guard.configure(port));
  const core::Inputs in = at_speed(25.0, 0.0);
  latctl::hal::CanFrame f;
  ASSERT_TRUE(stage.step(steering(0.0), in, {}, 0, f));
  ASSERT_EQ(guard.check(f, steering(0.0), in, {}), TxGuardReason::kNone);
  // A step of 1 deg at 25 m/s (0.15 allowed): replaced by a release at the last angle, next counter, right sum.
  ASSERT_TRUE(stage.step(steering(0.0), in, {}, 20'000'000, f));
  f.data[2] = static_cast<std::uint8_t>(f.data[2] + 17);  // +17 quanta = 0.974 deg
  f.data[7] = static_cast<std::uint8_t>(toyota_sum(f));
  EXPECT_EQ(guard.check(f, steering(0.0), in, {}), TxGuardReason::kRate);
  Lta l = decode_lta(f);
  EXPECT_FALSE(l.request || l.request2);
  EXPECT_EQ(l.angle_deg, 0.0);
  EXPECT_EQ(l.counter, 1U);
  EXPECT_EQ(f.data[7], toyota_sum(f));
  EXPECT_EQ(l.wind_down, 0U);
  // A wrong checksum, then a request outside ACTIVE / RAMP_OUT.
  ASSERT_TRUE(stage.step(steering(0.0), in, {}, 40'000'000, f));
  f.data[7] ^= 1U;
  EXPECT_EQ(guard.check(f, steering(0.0), in, {}), TxGuardReason::kChecksum);
  ASSERT_TRUE(stage.step(steering(0.0), in, {}, 60'000'000, f));
  core::Outputs standby = steering(0.0);
  standby.mode = core::Mode::kStandby;
  EXPECT_EQ(guard.check(f, standby, in, {}), TxGuardReason::kRequestMode);
  // A counter that skips one.
  ASSERT_TRUE(stage.step(steering(0.0), in, {}, 80'000'000, f));
  f.data[0] = static_cast<std::uint8_t>((f.data[0] & 0x81U) | (6U << 1));  // 6, where 5 is due
  f.data[7] = static_cast<std::uint8_t>(toyota_sum(f));
  EXPECT_EQ(guard.check(f, steering(0.0), in, {}), TxGuardReason::kCounter);
  EXPECT_EQ(decode_lta(f).counter, 4U);
  EXPECT_EQ(guard.stats().interventions, 4U);
}

TEST_F(ToyotaTx, TheLkaStageAndGuardHoldToyotasTorqueLimits) {
  const app::Port port = load("toyota_rav4_tssp");
  app::PortTxStage stage;
  ASSERT_EQ(stage.configure(port, 10'000'000), app::PortTxConfigStatus::kOk);
  EXPECT_EQ(stage.cycles_per_frame(), 1U);
  app::PortTxGuard guard;
  ASSERT_TRUE(guard.configure(port));
  // The wheel does not follow (0 deg measured) and the motor reports 200 units: up by 15 to 550 (200 + 350).
  const core::Inputs in = at_speed(20.0, 0.0);
  const app::MeasuredTorque motor{true, 200.0};
  latctl::hal::CanFrame f;
  int last = 0;
  for (int cycle = 0; cycle < 100; ++cycle) {
    ASSERT_TRUE(stage.step(steering(30.0), in, motor, cycle * 10'000'000LL, f));
    ASSERT_EQ(guard.check(f, steering(30.0), in, motor), TxGuardReason::kNone) << cycle;
    ASSERT_EQ(f.id, 0x2E4U);
    ASSERT_EQ(f.len, 5U);
    EXPECT_EQ(f.data[4], toyota_sum(f));
    EXPECT_EQ(f.data[0] & 1U, 1U);
    const int t = static_cast<std::int16_t>(static_cast<std::uint16_t>((f.data[1] << 8) | f.data[2]));
    EXPECT_EQ(t, std::min(15 * (cycle + 1), 550)) << cycle;
    last = t;
  }
  EXPECT_EQ(last, 550);
  // A frame with torque but no request is replaced (torque 0).
  ASSERT_TRUE(stage.step(steering(30.0), in, motor, 1'000'000'000, f));
  f.data[0] &= 0xFEU;
  f.data[4] = static_cast<std::uint8_t>(toyota_sum(f));
  EXPECT_EQ(guard.check(f, steering(30.0), in, motor), TxGuardReason::kTorque);
  EXPECT_EQ(f.data[1] | f.data[2], 0);
  EXPECT_EQ(f.data[4], toyota_sum(f));
  // From 0 again the stage is out of step with what went out; the motor now reports 0: 15 is fine, 400 is not.
  const app::MeasuredTorque idle{true, 0.0};
  ASSERT_TRUE(stage.step(steering(30.0), in, idle, 1'010'000'000, f));
  f.data[1] = 0x01;
  f.data[2] = 0x90;  // 400
  f.data[4] = static_cast<std::uint8_t>(toyota_sum(f));
  EXPECT_EQ(guard.check(f, steering(30.0), in, idle), TxGuardReason::kRate);
  EXPECT_EQ(guard.stats().by_reason[static_cast<std::size_t>(TxGuardReason::kTorque)], 1U);
}

// panda's real-time torque check, as the RAV4 port states it (450 per 250 ms), and the loader's refusal of limits
// under which the stage's own growth would break it (15 per frame over the 26 frames of a window is 390).
TEST_F(ToyotaTx, TheRealTimeLimitLoadsAndAPortWhoseRateWouldBreakItIsRefused) {
  const app::Port port = load("toyota_rav4_tssp");
  EXPECT_EQ(port.tx_message.rt_max_delta, 450.0);
  EXPECT_EQ(port.tx_message.rt_interval_ms, 250U);
  const fs::path shipped = latctl::test::source_dir() / "firmware/config/ports/toyota_rav4_tssp.toml";
  std::ifstream in(shipped);
  std::stringstream text;
  text << in.rdbuf();
  const std::string original = text.str();
  const fs::path dir = fs::temp_directory_path() / ("latctl_rt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto refused = [&](const std::string& from, const std::string& to, const std::vector<std::string>& expect) {
    std::string s = original;
    const auto at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    const fs::path file = dir / "p.toml";
    std::ofstream(file) << s;
    try {
      (void)app::load_port_file(file.string());
      ADD_FAILURE() << to << ": loaded";
    } catch (const latctl::config::ConfigError& e) {
      const std::string what = e.what();
      for (const std::string& x : expect) EXPECT_NE(what.find(x), std::string::npos) << what;
    }
  };
  refused("rt_max_delta = 450\n", "rt_max_delta = 300\n", {"tx.limits.rt_max_delta", "26 frames"});
  refused("rt_max_delta = 450\n", "rt_max_delta = 450.5\n", {"tx.limits.rt_max_delta", "whole number"});
  refused("rt_max_delta = 450\n", "", {"tx.limits.rt_interval_ms", "rt_max_delta is 0"});
  refused("rt_interval_ms = 250\n", "", {"tx.limits", "rt_interval_ms"});
  fs::remove_all(dir);
}

// The guard holds the real-time window on its own: a stage that grows the torque by 40 per frame (within a per-frame
// rate of 40, as a port without the loader's check could have it) reaches 425 in 100 ms and is refused at 465, the
// 12th frame of the first window, also when that frame is the one that closes the window; Toyota's own 15 per frame
// runs for 3 s without a refusal, the windows restarting every 260 ms at the torque reached.
TEST_F(ToyotaTx, ThePortGuardHoldsPandasRealTimeWindow) {
  app::Port fast = load("toyota_rav4_tssp");
  fast.tx_message.torque.rate_up_per_frame = 40.0;
  fast.tx_message.torque.max_error_to_measured = 0.0;
  app::PortTxStage stage;
  ASSERT_EQ(stage.configure(fast, 10'000'000), app::PortTxConfigStatus::kOk);
  app::PortTxGuard guard;
  ASSERT_TRUE(guard.configure(fast));
  const core::Inputs in = at_speed(20.0, 0.0);
  latctl::hal::CanFrame f;
  int refused_at = -1;
  for (int k = 0; k < 20 && refused_at < 0; ++k) {
    ASSERT_TRUE(stage.step(steering(30.0), in, {}, k * 10'000'000LL, f));
    const int t = static_cast<std::int16_t>(static_cast<std::uint16_t>((f.data[1] << 8) | f.data[2]));
    const TxGuardReason r = guard.check(f, steering(30.0), in, {});
    if (r != TxGuardReason::kNone) {
      EXPECT_EQ(r, TxGuardReason::kRate);
      EXPECT_EQ(t, 465);
      refused_at = k;
    } else {
      EXPECT_EQ(t, 25 + 40 * k) << k;  // the first step from 0 is the loop's min(up, down)
    }
  }
  EXPECT_EQ(refused_at, 11);
  EXPECT_EQ(f.data[0] & 1U, 0U);  // replaced by a release

  // The frame that closes a window is judged against it (as panda does) before it starts the next one: with a
  // 100 ms window the same ramp is refused on the same frame, 110 ms after the window began at 0.
  fast.tx_message.rt_interval_ms = 100;
  app::PortTxStage stage100;
  ASSERT_EQ(stage100.configure(fast, 10'000'000), app::PortTxConfigStatus::kOk);
  app::PortTxGuard guard100;
  ASSERT_TRUE(guard100.configure(fast));
  refused_at = -1;
  for (int k = 0; k < 20 && refused_at < 0; ++k) {
    ASSERT_TRUE(stage100.step(steering(30.0), in, {}, k * 10'000'000LL, f));
    if (guard100.check(f, steering(30.0), in, {}) != TxGuardReason::kNone) refused_at = k;
  }
  EXPECT_EQ(refused_at, 11);

  const app::Port rav4 = load("toyota_rav4_tssp");
  app::PortTxStage stock;
  ASSERT_EQ(stock.configure(rav4, 10'000'000), app::PortTxConfigStatus::kOk);
  app::PortTxGuard stock_guard;
  ASSERT_TRUE(stock_guard.configure(rav4));
  for (int k = 0; k < 300; ++k) {
    // The motor follows the command, so only the rates bind: 15 per frame up to the maximum.
    const app::MeasuredTorque motor{true, std::min(15.0 * k, 1500.0)};
    ASSERT_TRUE(stock.step(steering(90.0), in, motor, k * 10'000'000LL, f));
    ASSERT_EQ(stock_guard.check(f, steering(90.0), in, motor), TxGuardReason::kNone) << k;
  }
  EXPECT_EQ(static_cast<std::int16_t>(static_cast<std::uint16_t>((f.data[1] << 8) | f.data[2])), 1500);
}

}  // namespace
