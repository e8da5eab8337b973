// RX checks and the latest-value store on latctl's own table, with frames built by hand (hand_frames.hpp): every
// rejection class, timeouts, counter continuity, E2E persistence, lane A/B assembly and the one sign conversion.
// The table's configuration, own ids and two-bus ports are in rx_table_test.cpp.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <set>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "hand_frames.hpp"
#include "latctl/app/latctl_rx.hpp"
#include "latctl/app/rx_checks.hpp"
#include "latctl/app/signal_store.hpp"

namespace app = latctl::app;
namespace hf = latctl::apptest;
using app::RxResult;
using latctl::core::Health;
using latctl::hal::CanFrame;

namespace {

constexpr std::int64_t kMs = 1'000'000;

class RxTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto table = app::latctl_rx_table();
    ASSERT_EQ(rx.configure(table), app::RxTableStatus::kOk);
    store.configure({}, port);
  }
  const latctl::app::Port port = latctl::app::latctl_port();
  RxResult feed(const CanFrame& f, std::int64_t t) {
    const auto v = rx.check(f, t);
    if (v.result == RxResult::kAccepted) store.accept(v.index, f, t);
    return v.result;
  }
  latctl::core::Inputs inputs(std::int64_t now) {
    rx.update(now);
    latctl::core::Inputs in;
    store.fill(rx, now, 0, in);
    return in;
  }
  static constexpr std::uint8_t kVd = app::index_of(app::LatctlRx::kVehicleDynamics);
  app::RxChecker rx;
  app::SignalStore store;
};

TEST_F(RxTest, AcceptsAWellFormedFrameAndStoresItsValues) {
  EXPECT_EQ(feed(hf::vehicle_dynamics(0, 12.34, -0.0567), 0), RxResult::kAccepted);
  const auto in = inputs(1 * kMs);
  EXPECT_NEAR(in.speed_mps, 12.34, 1e-9);
  EXPECT_NEAR(in.yaw_rate_rad_s, -0.0567, 1e-9);
  EXPECT_EQ(in.speed_health, Health::kFresh);
  EXPECT_EQ(in.yaw_rate_health, Health::kFresh);
  EXPECT_NEAR(store.age_s(app::SignalId::kSpeed, 1 * kMs), 0.001, 1e-12);
  // Never received: invalid, not merely stale.
  EXPECT_EQ(in.eps_health, Health::kInvalid);
  EXPECT_EQ(in.request_health, Health::kInvalid);
  EXPECT_EQ(in.left_lane.health, Health::kInvalid);
}

TEST_F(RxTest, UnknownIdsAndErrorFramesAreIgnoredNotRejected) {
  CanFrame foreign = hf::vehicle_dynamics(0, 5.0, 0.0);
  foreign.id = 0x101;
  EXPECT_EQ(feed(foreign, 0), RxResult::kUnknownId);
  CanFrame extended = hf::vehicle_dynamics(0, 5.0, 0.0);
  extended.extended = true;  // 29-bit 0x00000100 is another message
  EXPECT_EQ(feed(extended, 0), RxResult::kUnknownId);
  CanFrame err = hf::vehicle_dynamics(0, 5.0, 0.0);
  err.error = true;
  EXPECT_EQ(feed(err, 0), RxResult::kErrorFrame);
  // Our own transmit ids are not in the receive table either.
  EXPECT_EQ(feed(hf::base(0x200, 4, 0), 0), RxResult::kUnknownId);
  EXPECT_EQ(feed(hf::base(0x210, 8, 0), 0), RxResult::kUnknownId);
  EXPECT_EQ(rx.frames_ignored(), 5U);
  EXPECT_EQ(rx.frames_rejected(), 0U);
  EXPECT_EQ(inputs(0).speed_health, Health::kInvalid);
}

TEST_F(RxTest, LengthAndFormatViolationsAreRejected) {
  CanFrame shortf = hf::vehicle_dynamics(0, 5.0, 0.0);
  shortf.len = 7;
  EXPECT_EQ(feed(shortf, 0), RxResult::kTruncated);
  CanFrame empty = hf::vehicle_dynamics(0, 5.0, 0.0);
  empty.len = 0;
  EXPECT_EQ(feed(empty, 0), RxResult::kTruncated);
  CanFrame longf = hf::lka_request(0, true);
  longf.len = 3;
  EXPECT_EQ(feed(longf, 0), RxResult::kWrongDlc);
  CanFrame rawdlc = hf::vehicle_dynamics(0, 5.0, 0.0);
  rawdlc.len8_dlc = 12;
  EXPECT_EQ(feed(rawdlc, 0), RxResult::kWrongDlc);
  CanFrame remote = hf::vehicle_dynamics(0, 5.0, 0.0);
  remote.remote = true;
  EXPECT_EQ(feed(remote, 0), RxResult::kWrongFormat);
  CanFrame fd = hf::vehicle_dynamics(0, 5.0, 0.0);
  fd.fd = true;
  EXPECT_EQ(feed(fd, 0), RxResult::kWrongFormat);
  EXPECT_EQ(rx.frames_rejected(), 6U);
  EXPECT_EQ(rx.stats(kVd).by_result[static_cast<std::size_t>(RxResult::kTruncated)], 2U);
  EXPECT_EQ(inputs(0).speed_health, Health::kInvalid);
}

TEST_F(RxTest, EverySingleBitFlipIsCaughtByTheChecksum) {
  const CanFrame good = hf::vehicle_dynamics(3, 20.0, 0.01);
  for (int byte = 0; byte < 8; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      rx.reset();
      CanFrame f = good;
      f.data[static_cast<std::size_t>(byte)] ^= static_cast<std::uint8_t>(1U << bit);
      EXPECT_EQ(rx.check(f, 0).result, RxResult::kBadChecksum) << "byte " << byte << " bit " << bit;
    }
  }
  // The CRC covers the id: the same payload under another table id fails.
  rx.reset();
  CanFrame moved = good;
  moved.id = 0x110;
  EXPECT_EQ(rx.check(moved, 0).result, RxResult::kBadChecksum);
}

TEST_F(RxTest, CounterMustStepByOneModulo16) {
  std::int64_t t = 0;
  for (int i = 0; i < 20; ++i, t += 10 * kMs) {
    EXPECT_EQ(feed(hf::vehicle_dynamics(static_cast<std::uint8_t>(i % 16), 10.0 + i, 0.0), t), RxResult::kAccepted);
  }
  // 19 % 16 = 3 was the last one.
  EXPECT_EQ(feed(hf::vehicle_dynamics(3, 99.0, 0.0), t), RxResult::kCounterRepeated);
  EXPECT_EQ(feed(hf::vehicle_dynamics(6, 98.0, 0.0), t), RxResult::kCounterJump);
  EXPECT_NEAR(inputs(t).speed_mps, 29.0, 1e-9);  // neither rejected value reached the store
  // After a jump the sequence continues from the jumped-to counter.
  EXPECT_EQ(feed(hf::vehicle_dynamics(7, 30.0, 0.0), t + 10 * kMs), RxResult::kAccepted);
  EXPECT_NEAR(inputs(t + 10 * kMs).speed_mps, 30.0, 1e-9);
  EXPECT_EQ(rx.stats(kVd).by_result[static_cast<std::size_t>(RxResult::kCounterRepeated)], 1U);
  EXPECT_EQ(rx.stats(kVd).by_result[static_cast<std::size_t>(RxResult::kCounterJump)], 1U);
}

TEST_F(RxTest, ValuesOutsideTheDbcRangeAreRejected) {
  // 100.01 m/s: raw 10001 fits the 16 bits but not the DBC [-100|100].
  EXPECT_EQ(feed(hf::vehicle_dynamics(0, 100.01, 0.0), 0), RxResult::kOutOfRange);
  EXPECT_EQ(feed(hf::vehicle_dynamics(1, 50.0, 3.2), 0), RxResult::kOutOfRange);  // yaw rate beyond +-3 rad/s
  // EPS_STATE 4 has no meaning (0..3).
  EXPECT_EQ(feed(hf::eps_status(0, 4, 0.0, 0.0, 0.0), 0), RxResult::kOutOfRange);
  // Lane C2 beyond +-0.02 1/m (the raw field reaches +-0.032).
  EXPECT_EQ(feed(hf::lane_a(0x766, 3, -1.8, 0.025, 0.0), 0), RxResult::kOutOfRange);
  // Driver torque beyond +-20 Nm (12 bits reach +-20.48).
  EXPECT_EQ(feed(hf::eps_status(1, 1, 0.0, 0.0, 20.3), 0), RxResult::kOutOfRange);
  const auto in = inputs(0);
  EXPECT_EQ(in.speed_health, Health::kInvalid);
  EXPECT_EQ(in.eps_health, Health::kInvalid);
  EXPECT_EQ(rx.frames_rejected(), 5U);
  // The E2E layer was intact: values that are absurd are not an E2E failure.
  EXPECT_EQ(rx.e2e_score(kVd), 0U);
}

TEST_F(RxTest, NonFiniteSignalsAreRejected) {
  // latctl.dbc has no float signals, so a table with one (SIG_VALTYPE_ float, 32 bits) shows the class.
  static constexpr std::array<latctl::dbc::SignalDesc, 1> kSignals{{
      {{0, 32, latctl::dbc::ByteOrder::kIntel, false, latctl::dbc::ValueType::kFloat32}, 1.0, 0.0, 0.0, 0.0},
  }};
  static constexpr latctl::dbc::MessageDesc kDesc{0x345, false, 4, 10, kSignals, {}};
  const std::array<app::RxSpec, 1> table{{{&kDesc, 5}}};
  app::RxChecker checker;
  ASSERT_EQ(checker.configure(table), app::RxTableStatus::kOk);
  const auto frame_with = [](float v) {
    CanFrame f = hf::base(0x345, 4, 0);
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(bits >> (8 * i));
    return f;
  };
  EXPECT_EQ(checker.check(frame_with(1.5F), 0).result, RxResult::kAccepted);
  EXPECT_EQ(checker.check(frame_with(std::nanf("")), 0).result, RxResult::kNotFinite);
  EXPECT_EQ(checker.check(frame_with(INFINITY), 0).result, RxResult::kNotFinite);
  EXPECT_EQ(checker.check(frame_with(-INFINITY), 0).result, RxResult::kNotFinite);
  EXPECT_EQ(checker.total(RxResult::kNotFinite), 3U);
}

// A timeout judged at a cycle restarts the sequence too: a frame delivered after that cycle but stamped inside the
// timeout (40 ms after the last, within 50 ms; no gap on arrival) may carry any counter (0 -> 5 is no jump).
TEST_F(RxTest, ATimeoutSeenAtACycleRestartsTheSequenceForALateDeliveredFrame) {
  ASSERT_EQ(feed(hf::vehicle_dynamics(0, 10.0, 0.0), 0), RxResult::kAccepted);
  EXPECT_EQ(inputs(60 * kMs).speed_health, Health::kStale);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
  EXPECT_EQ(feed(hf::vehicle_dynamics(5, 10.0, 0.0), 40 * kMs), RxResult::kAccepted);
}

TEST_F(RxTest, MessagesTimeOutAfterTheirPeriodsAndRestartTheirSequence) {
  ASSERT_EQ(feed(hf::vehicle_dynamics(5, 10.0, 0.0), 0), RxResult::kAccepted);
  // 10 ms period x 5 periods.
  EXPECT_EQ(inputs(50 * kMs).speed_health, Health::kFresh);
  EXPECT_EQ(inputs(50 * kMs + 1).speed_health, Health::kStale);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
  EXPECT_EQ(inputs(80 * kMs).speed_health, Health::kStale);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);  // one timeout, counted once
  // After the timeout any counter restarts the sequence (5 -> 11 would be a jump otherwise).
  EXPECT_EQ(feed(hf::vehicle_dynamics(11, 12.0, 0.0), 90 * kMs), RxResult::kAccepted);
  EXPECT_EQ(inputs(90 * kMs).speed_health, Health::kFresh);
  // LKA_REQUEST: 50 ms x 5 = 250 ms.
  ASSERT_EQ(feed(hf::lka_request(0, true), 0), RxResult::kAccepted);
  EXPECT_EQ(inputs(250 * kMs).request_health, Health::kFresh);
  EXPECT_EQ(inputs(250 * kMs + 1).request_health, Health::kStale);
  EXPECT_TRUE(inputs(250 * kMs + 1).lka_request);  // the value stays; the health says not to use it
}

TEST_F(RxTest, PersistentChecksumFailuresRaiseTheE2eFlagAndDrainWithGoodFrames) {
  ASSERT_EQ(feed(hf::vehicle_dynamics(0, 10.0, 0.0), 0), RxResult::kAccepted);
  CanFrame bad = hf::vehicle_dynamics(1, 10.0, 0.0);
  bad.data[0] ^= 0xFF;
  // Weight 3, threshold 10: three failures (score 9) are not yet persistent, the fourth (12) is.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(feed(bad, 0), RxResult::kBadChecksum);
  EXPECT_FALSE(inputs(0).e2e.vehicle_dynamics);
  EXPECT_EQ(feed(bad, 0), RxResult::kBadChecksum);
  EXPECT_TRUE(inputs(0).e2e.vehicle_dynamics);
  EXPECT_TRUE(inputs(0).e2e.any());
  EXPECT_EQ(rx.stats(kVd).e2e_failure_onsets, 1U);
  // Corrupt frames did not move the sequence: counter 1 is still the next one. Score 12 drains by 1 per good
  // frame: the flag holds through 11 good frames and clears on the 12th.
  for (int i = 1; i <= 11; ++i) {
    EXPECT_EQ(feed(hf::vehicle_dynamics(static_cast<std::uint8_t>(i % 16), 10.0, 0.0), 0), RxResult::kAccepted);
  }
  EXPECT_TRUE(inputs(0).e2e.vehicle_dynamics);
  EXPECT_EQ(feed(hf::vehicle_dynamics(12, 10.0, 0.0), 0), RxResult::kAccepted);
  EXPECT_FALSE(inputs(0).e2e.vehicle_dynamics);
}

TEST_F(RxTest, OneLostFrameIsNotAPersistentFailureButAStuckCounterIs) {
  std::uint8_t c = 0;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(feed(hf::eps_status(c++, 1, 0.0, 0.0, 0.0), 0), RxResult::kAccepted);
  ++c;  // frame lost on the bus: the next one is accepted (e2e_max_lost_frames 1), the loss scored once
  EXPECT_EQ(feed(hf::eps_status(c++, 1, 0.0, 0.0, 0.0), 0), RxResult::kAccepted);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(feed(hf::eps_status(c++, 1, 0.0, 0.0, 0.0), 0), RxResult::kAccepted);
  EXPECT_FALSE(inputs(0).e2e.eps_status);
  // A sender stuck on its last counter value.
  const auto stuck = static_cast<std::uint8_t>(c - 1);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(feed(hf::eps_status(stuck, 1, 0.0, 0.0, 0.0), 0), RxResult::kCounterRepeated);
  }
  EXPECT_TRUE(inputs(0).e2e.eps_status);
  EXPECT_FALSE(inputs(0).e2e.vehicle_dynamics);
}

TEST_F(RxTest, EpsStateMapsOntoTheControllersStates) {
  // latctl.dbc: 0 NOT_READY, 1 READY, 2 FAULT, 3 ACTIVE (following commands now: ready to the controller).
  const std::array<latctl::core::EpsState, 4> expected{latctl::core::EpsState::kNotReady,
                                                       latctl::core::EpsState::kReady, latctl::core::EpsState::kFault,
                                                       latctl::core::EpsState::kReady};
  for (std::uint8_t s = 0; s < 4; ++s) {
    rx.reset();
    store.reset();
    ASSERT_EQ(feed(hf::eps_status(0, s, -12.3, 45.6, -1.5), 0), RxResult::kAccepted);
    const auto in = inputs(0);
    EXPECT_EQ(in.eps_state, expected[s]) << "EPS_STATE " << int(s);
    EXPECT_NEAR(in.swa_meas_deg, -12.3, 1e-9);
    EXPECT_NEAR(in.swa_rate_meas_deg_s, 45.6, 1e-9);
    EXPECT_NEAR(in.driver_torque_nm, -1.5, 1e-9);
    EXPECT_EQ(in.eps_health, Health::kFresh);
  }
}

TEST_F(RxTest, LanePairsBecomeIsoLinesAtTheEarlierFrameTime) {
  // Mobileye sign: left line 1.7 m to the LEFT is C0 = -1.7; curving right (C2 > 0) in Mobileye is curving
  // right in ISO too, i.e. negative ISO C2.
  ASSERT_EQ(feed(hf::lane_a(0x766, 3, -1.7, 0.001, 2e-5, 100 * kMs), 100 * kMs), RxResult::kAccepted);
  EXPECT_EQ(inputs(101 * kMs).left_lane.health, Health::kInvalid);  // half a line is no line
  ASSERT_EQ(feed(hf::lane_b(0x767, 0.02, 55.0, true, 101 * kMs), 101 * kMs), RxResult::kAccepted);
  ASSERT_EQ(feed(hf::lane_a(0x768, 2, 1.9, 0.001, 2e-5, 102 * kMs), 102 * kMs), RxResult::kAccepted);
  ASSERT_EQ(feed(hf::lane_b(0x769, 0.02, 40.0, true, 102 * kMs), 102 * kMs), RxResult::kAccepted);
  const auto in = inputs(110 * kMs);
  // Quantisation: C0 1/256 m, C1 1/1024 rad, C2 ~1e-6, C3 ~4e-9.
  EXPECT_NEAR(in.left_lane.c0_m, 1.7, 1.0 / 512);
  EXPECT_NEAR(in.left_lane.c1_rad, -0.02, 1.0 / 2048);
  EXPECT_NEAR(in.left_lane.c2_per_m, -0.001, 1e-6);
  EXPECT_NEAR(in.left_lane.c3_per_m2, -2e-5, 4e-9);
  EXPECT_EQ(in.left_lane.quality, 3);
  EXPECT_NEAR(in.left_lane.view_range_m, 55.0, 1.0 / 256);
  EXPECT_NEAR(in.left_lane.arrival_time_s, 0.100, 1e-12);
  EXPECT_EQ(in.left_lane.health, Health::kFresh);
  EXPECT_NEAR(in.right_lane.c0_m, -1.9, 1.0 / 512);
  EXPECT_EQ(in.right_lane.quality, 2);
  EXPECT_NEAR(in.right_lane.arrival_time_s, 0.102, 1e-12);
  // 50 ms x 5 after the frame time, the line is stale.
  EXPECT_EQ(inputs(350 * kMs).left_lane.health, Health::kFresh);
  EXPECT_EQ(inputs(350 * kMs + 1).left_lane.health, Health::kStale);
}

TEST_F(RxTest, LaneHalvesOfDifferentCameraFramesAreNotPaired) {
  ASSERT_EQ(feed(hf::lane_a(0x766, 3, -1.7, 0.0, 0.0, 0), 0), RxResult::kAccepted);
  // B 30 ms later: beyond the 20 ms window.
  ASSERT_EQ(feed(hf::lane_b(0x767, 0.0, 50.0, true, 30 * kMs), 30 * kMs), RxResult::kAccepted);
  EXPECT_EQ(inputs(31 * kMs).left_lane.health, Health::kInvalid);
  EXPECT_EQ(store.lane_stats(true).unpaired, 1U);
  // Its own A arrives: the pair completes at A's time.
  ASSERT_EQ(feed(hf::lane_a(0x766, 3, -1.6, 0.0, 0.0, 35 * kMs), 35 * kMs), RxResult::kAccepted);
  const auto in = inputs(36 * kMs);
  EXPECT_EQ(in.left_lane.health, Health::kFresh);
  EXPECT_NEAR(in.left_lane.c0_m, 1.6, 1.0 / 512);
  EXPECT_NEAR(in.left_lane.arrival_time_s, 0.030, 1e-12);
  // Two A frames in a row: the first never found its B.
  ASSERT_EQ(feed(hf::lane_a(0x766, 3, -1.6, 0.0, 0.0, 80 * kMs), 80 * kMs), RxResult::kAccepted);
  ASSERT_EQ(feed(hf::lane_a(0x766, 3, -1.6, 0.0, 0.0, 130 * kMs), 130 * kMs), RxResult::kAccepted);
  EXPECT_EQ(store.lane_stats(true).unpaired, 2U);
  EXPECT_EQ(store.lane_stats(true).pairs, 1U);
}

TEST_F(RxTest, UnavailableViewRangeReadsAsZero) {
  ASSERT_EQ(feed(hf::lane_a(0x768, 3, 1.8, 0.0, 0.0), 0), RxResult::kAccepted);
  ASSERT_EQ(feed(hf::lane_b(0x769, 0.0, 60.0, false), 0), RxResult::kAccepted);
  EXPECT_EQ(inputs(0).right_lane.view_range_m, 0.0);
}

// at 5.1 periods the frame after the gap arrives between two cycles, none of which saw the message stale, and the
// gap is judged on arrival: the next cycle sees it stale, once, and the timeout is counted.
TEST_F(RxTest, TimeoutsAreExactAtTheBoundaryAndJudgedOnArrival) {
  std::uint8_t c = 0;
  std::int64_t t = 500'000;  // frames 0.5 ms after a cycle tick
  ASSERT_EQ(feed(hf::vehicle_dynamics(c++, 10.0, 0.0), t), RxResult::kAccepted);
  for (int k = 0; k < 20; ++k) {
    const std::int64_t next = t + 49 * kMs;  // 4.9 periods
    for (std::int64_t tick = (t / (10 * kMs) + 1) * 10 * kMs; tick < next; tick += 10 * kMs) {
      ASSERT_EQ(inputs(tick).speed_health, Health::kFresh) << k << " " << tick;
    }
    t = next;
    ASSERT_EQ(feed(hf::vehicle_dynamics(c, 10.0, 0.0), t), RxResult::kAccepted);
    c = static_cast<std::uint8_t>((c + 1) % 16);
  }
  EXPECT_EQ(rx.stats(kVd).timeouts, 0U);
  // 5.1 periods: every cycle tick before the frame still sees it fresh (the last one 49.x ms after the frame) ...
  const std::int64_t gap_end = t + 51 * kMs;
  for (std::int64_t tick = (t / (10 * kMs) + 1) * 10 * kMs; tick < gap_end; tick += 10 * kMs) {
    const std::int64_t age = tick - t;
    ASSERT_EQ(inputs(tick).speed_health, age <= 50 * kMs ? Health::kFresh : Health::kStale) << tick;
  }
  // ... but the gap is seen when the frame arrives: the next cycle is stale, the one after fresh again.
  ASSERT_EQ(feed(hf::vehicle_dynamics(c, 10.0, 0.0), gap_end), RxResult::kAccepted);
  const std::int64_t tick = (gap_end / (10 * kMs) + 1) * 10 * kMs;
  EXPECT_EQ(inputs(tick).speed_health, Health::kStale);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
  EXPECT_EQ(inputs(tick + 10 * kMs).speed_health, Health::kFresh);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
}

// "Late by more than its timeout": a message exactly 5 periods (50 ms) old is still fresh, 1 ns later it is stale,
// in the cycle's update and in the health a caller asks for alike.
TEST_F(RxTest, AMessageExactlyItsTimeoutOldIsFreshAndOneNanosecondMoreIsStale) {
  const std::int64_t t = 7 * kMs;
  ASSERT_EQ(feed(hf::vehicle_dynamics(0, 10.0, 0.0), t), RxResult::kAccepted);
  EXPECT_EQ(inputs(t + 50 * kMs).speed_health, Health::kFresh);
  EXPECT_EQ(rx.health(kVd, t + 50 * kMs), Health::kFresh);
  EXPECT_EQ(rx.stats(kVd).timeouts, 0U);
  EXPECT_EQ(rx.health(kVd, t + 50 * kMs + 1), Health::kStale);
  EXPECT_EQ(inputs(t + 50 * kMs + 1).speed_health, Health::kStale);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
}

TEST_F(RxTest, AFrameStampedBeforeThePreviousOneIsRejectedAndTheGenuineOneAccepted) {
  ASSERT_EQ(feed(hf::vehicle_dynamics(1, 10.0, 0.0), 20 * kMs), RxResult::kAccepted);
  // Valid CRC and the next counter, but stamped 10 ms before the frame already accepted.
  EXPECT_EQ(feed(hf::vehicle_dynamics(2, 30.0, 0.0), 10 * kMs), RxResult::kOutOfOrder);
  EXPECT_NEAR(inputs(25 * kMs).speed_mps, 10.0, 1e-9);
  EXPECT_NEAR(store.age_s(latctl::app::SignalId::kSpeed, 25 * kMs), 0.005, 1e-12);  // not aged by it
  EXPECT_EQ(feed(hf::vehicle_dynamics(2, 11.0, 0.0), 30 * kMs), RxResult::kAccepted);
  EXPECT_EQ(rx.total(RxResult::kOutOfOrder), 1U);
  EXPECT_EQ(rx.stats(kVd).by_result[static_cast<std::size_t>(RxResult::kOutOfOrder)], 1U);
  EXPECT_EQ(rx.e2e_score(kVd), 0U);  // not an E2E failure
}

// Frames lost on the bus (never received; their counter values used up by the sender): up to
// e2e_max_lost_frames (1) of them, the frame after is accepted, its values reach the store, the loss is counted
// and scored as one failure (+3), and good frames drain it again.
TEST_F(RxTest, AFrameAfterOneLostFrameIsAcceptedCountedAndScoredOnce) {
  std::int64_t t = 0;
  std::uint8_t c = 0;
  for (int i = 0; i < 5; ++i, t += 10 * kMs)
    ASSERT_EQ(feed(hf::vehicle_dynamics(c++, 10.0, 0.0), t), RxResult::kAccepted);
  ++c;
  t += 10 * kMs;
  EXPECT_EQ(feed(hf::vehicle_dynamics(c++, 12.5, 0.0), t), RxResult::kAccepted);
  EXPECT_NEAR(inputs(t).speed_mps, 12.5, 1e-9);
  EXPECT_EQ(rx.stats(kVd).frames_lost, 1U);
  EXPECT_EQ(rx.frames_lost(), 1U);
  EXPECT_EQ(rx.e2e_score(kVd), 3U);
  EXPECT_EQ(rx.frames_rejected(), 0U);
  for (int i = 0; i < 3; ++i) {
    t += 10 * kMs;
    ASSERT_EQ(feed(hf::vehicle_dynamics(c++, 10.0, 0.0), t), RxResult::kAccepted);
  }
  EXPECT_EQ(rx.e2e_score(kVd), 0U);
  EXPECT_EQ(rx.frames_lost(), 1U);
  // Two lost in a row: more than the tolerance, a jump (rejected, +3, and the sequence resynchronises).
  c = static_cast<std::uint8_t>((c + 2) % 16);
  t += 10 * kMs;
  EXPECT_EQ(feed(hf::vehicle_dynamics(c++, 20.0, 0.0), t), RxResult::kCounterJump);
  EXPECT_NEAR(inputs(t).speed_mps, 10.0, 1e-9);
  EXPECT_EQ(rx.frames_lost(), 1U);  // a jump is not counted as lost frames
  t += 10 * kMs;
  EXPECT_EQ(feed(hf::vehicle_dynamics(c++, 21.0, 0.0), t), RxResult::kAccepted);
}

// A bus that loses every other frame of a message: each frame that arrives is accepted but scores +3, so the
// failure is persistent with the fourth (3, 6, 9, 12 >= 10), as four rejected jumps were.
TEST_F(RxTest, LosingEveryOtherFrameIsAPersistentFailure) {
  std::int64_t t = 0;
  ASSERT_EQ(feed(hf::vehicle_dynamics(0, 10.0, 0.0), t), RxResult::kAccepted);
  for (int i = 1; i <= 4; ++i) {
    t += 20 * kMs;
    EXPECT_EQ(feed(hf::vehicle_dynamics(static_cast<std::uint8_t>((2 * i) % 16), 10.0, 0.0), t), RxResult::kAccepted);
    EXPECT_EQ(rx.e2e_failed(kVd), i == 4) << i;
  }
  EXPECT_EQ(rx.e2e_score(kVd), 12U);
  EXPECT_EQ(rx.stats(kVd).frames_lost, 4U);
  EXPECT_EQ(rx.stats(kVd).e2e_failure_onsets, 1U);
  EXPECT_TRUE(inputs(t).e2e.vehicle_dynamics);
}

// The tolerance is a parameter: 0 is the strict sequence (one lost frame makes the next a jump), 2 takes two lost
// frames; corrupt frames in between widen the window by one each, as before, and are not counted as lost.
TEST(RxLostFrames, TheToleranceIsAParameterAndCorruptFramesAddToIt) {
  const auto table = app::latctl_rx_table();
  constexpr std::uint8_t kVd = app::index_of(app::LatctlRx::kVehicleDynamics);
  const auto run = [&](std::uint32_t max_lost, const std::vector<std::pair<std::uint8_t, bool>>& frames) {
    app::RxChecker rx;
    app::RxCheckParams p;
    p.e2e_max_lost_frames = max_lost;
    EXPECT_EQ(rx.configure(table, p), app::RxTableStatus::kOk);
    std::vector<RxResult> out;
    std::int64_t t = 0;
    for (const auto& [counter, corrupt] : frames) {
      CanFrame f = hf::vehicle_dynamics(counter, 10.0, 0.0);
      if (corrupt) f.data[0] ^= 0x5A;
      out.push_back(rx.check(f, t += 10 * kMs).result);
    }
    return std::make_pair(out, rx.stats(kVd).frames_lost);
  };
  using V = std::vector<RxResult>;
  constexpr RxResult kA = RxResult::kAccepted;
  constexpr RxResult kJ = RxResult::kCounterJump;
  constexpr RxResult kC = RxResult::kBadChecksum;
  EXPECT_EQ(run(0, {{0, false}, {2, false}, {3, false}}), std::make_pair(V{kA, kJ, kA}, std::uint64_t{0}));
  EXPECT_EQ(run(2, {{0, false}, {3, false}, {7, false}}), std::make_pair(V{kA, kA, kJ}, std::uint64_t{2}));
  // One corrupt frame (counter 1), then 3: one step for the corrupt frame, one lost (2).
  EXPECT_EQ(run(1, {{0, false}, {1, true}, {3, false}}), std::make_pair(V{kA, kC, kA}, std::uint64_t{1}));
  // One corrupt frame, then 2: nothing lost.
  EXPECT_EQ(run(1, {{0, false}, {1, true}, {2, false}}), std::make_pair(V{kA, kC, kA}, std::uint64_t{0}));
  // One corrupt frame, then 4: two lost, beyond the tolerance.
  EXPECT_EQ(run(1, {{0, false}, {1, true}, {4, false}}), std::make_pair(V{kA, kC, kJ}, std::uint64_t{0}));
  // The first frame starts the sequence whatever its counter, also one that would be two steps after the
  // sequence's initial value (0): nothing lost.
  EXPECT_EQ(run(1, {{2, false}, {3, false}}), std::make_pair(V{kA, kA}, std::uint64_t{0}));
  // Corrupt frames that were not what they claimed: the good frame right after the last good one still follows.
  EXPECT_EQ(run(1, {{0, false}, {1, true}, {1, false}}), std::make_pair(V{kA, kC, kA}, std::uint64_t{0}));
  EXPECT_EQ(run(1, {{0, false}, {1, true}, {2, true}, {1, false}}),
            std::make_pair(V{kA, kC, kC, kA}, std::uint64_t{0}));
  // A tolerance as wide as the counter (14 of 16 values): every counter but a repeat follows.
  EXPECT_EQ(run(14, {{0, false}, {15, false}, {15, false}}),
            std::make_pair(V{kA, kA, RxResult::kCounterRepeated}, std::uint64_t{14}));
}

// One corrupt frame in eight: only the corrupt ones are lost (12.5 %), not also the good frame after each (the
// counter may skip as many steps as frames were lost), the leaky score stays far below its threshold, and the
// score the status reports is the per-message maximum.
TEST_F(RxTest, OneBadChecksumInEightLosesOnlyTheBadFrames) {
  int accepted = 0;
  int bad = 0;
  for (int k = 0; k < 80; ++k) {
    CanFrame f = hf::vehicle_dynamics(static_cast<std::uint8_t>(k % 16), 10.0, 0.0);
    if (k % 8 == 7) {
      f.data[0] ^= 0x5A;
      ++bad;
    }
    if (feed(f, k * 10 * kMs) == RxResult::kAccepted) ++accepted;
  }
  EXPECT_EQ(bad, 10);
  EXPECT_EQ(accepted, 70);
  EXPECT_EQ(rx.total(RxResult::kCounterJump), 0U);
  EXPECT_EQ(rx.total(RxResult::kBadChecksum), 10U);
  EXPECT_FALSE(rx.e2e_failed(kVd));
  // +3 for the bad frame, -1 for each of the 7 good ones: at most 3 right after a bad frame.
  EXPECT_LE(rx.e2e_score_max(), 3U);
  // A real jump (two frames lost without a trace) is still one.
  EXPECT_EQ(feed(hf::vehicle_dynamics(static_cast<std::uint8_t>((80 + 2) % 16), 10.0, 0.0), 800 * kMs),
            RxResult::kCounterJump);
}

// The per-message queries answer for an index outside the table as for a message never received: invalid, no
// E2E failure, score 0, no timeout.
TEST_F(RxTest, QueriesOutsideTheTableAnswerAsForNothingReceived) {
  const auto outside = static_cast<std::uint8_t>(app::latctl_rx_table().size());
  EXPECT_EQ(rx.health(outside, 0), Health::kInvalid);
  EXPECT_EQ(rx.health(app::RxChecker::kNoMessage, 0), Health::kInvalid);
  EXPECT_FALSE(rx.e2e_failed(outside));
  EXPECT_EQ(rx.e2e_score(outside), 0U);
  EXPECT_EQ(rx.timeout_ns(outside), 0);
  EXPECT_EQ(rx.timeout_ns(kVd), 50 * kMs);  // VEHICLE_DYNAMICS: 5 periods of 10 ms
}

// However many corrupt frames in a row (256 here, where an 8-bit run counter would wrap to 0), the next frame with
// a good CRC may be as far ahead as the 4-bit counter can be: 7 steps is accepted, not a jump. The persistent E2E
// failure starts once, at its onset, and the score stops at 2 x threshold (2 x 10).
TEST_F(RxTest, ALongRunOfCorruptFramesNeitherWrapsTheSequenceNorCountsTheOnsetTwice) {
  ASSERT_EQ(feed(hf::vehicle_dynamics(0, 10.0, 0.0), 0), RxResult::kAccepted);
  for (int i = 0; i < 256; ++i) {
    CanFrame bad = hf::vehicle_dynamics(static_cast<std::uint8_t>((i + 1) % 16), 10.0, 0.0);
    bad.data[2] ^= 0x01;  // one bit of VEHICLE_SPEED
    ASSERT_EQ(feed(bad, 5 * kMs), RxResult::kBadChecksum) << i;
  }
  EXPECT_TRUE(rx.e2e_failed(kVd));
  EXPECT_EQ(rx.stats(kVd).e2e_failure_onsets, 1U);
  EXPECT_EQ(rx.e2e_score(kVd), 2U * app::RxCheckParams{}.e2e_threshold);
  EXPECT_EQ(feed(hf::vehicle_dynamics(7, 10.0, 0.0), 6 * kMs), RxResult::kAccepted);
}

}  // namespace
