// The RX checker at its edges, one behaviour per test: what a configuration leaves behind (a failed one, a smaller
// one, a reset), the lookups at the limits of the id spaces and of the table, the timeout judged on arrival at its
// exact boundary and counted once, and the corrupt-frame run at the counter's limit. Frames are built by hand
// (hand_frames.hpp) or from one-byte descriptors written here.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <span>

#include "hand_frames.hpp"
#include "latctl/app/latctl_rx.hpp"
#include "latctl/app/rx_checks.hpp"

namespace app = latctl::app;
namespace hf = latctl::apptest;
using app::RxResult;
using latctl::core::Health;
using latctl::dbc::ByteOrder;
using latctl::dbc::MessageDesc;
using latctl::dbc::SignalDesc;
using latctl::dbc::ValueType;
using latctl::hal::CanFrame;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint8_t kVd = app::index_of(app::LatctlRx::kVehicleDynamics);
inline constexpr std::array<SignalDesc, 1> kByte{{{{0, 8, ByteOrder::kIntel, false, ValueType::kInteger}}}};

CanFrame one_byte(std::uint32_t id, std::uint8_t bus = 0, bool extended = false) {
  CanFrame f = hf::base(id, 1, 0);
  f.bus = bus;
  f.extended = extended;
  return f;
}

// A configuration that fails leaves a checker that knows nothing: no message, no own id, no state of the table
// before it.
TEST(RxTableLifecycle, AFailedConfigurationLeavesNothingOfThePreviousTable) {
  app::RxChecker rx;
  const auto table = app::latctl_rx_table();
  ASSERT_EQ(rx.configure(table, {}, app::latctl_command_ids()), app::RxTableStatus::kOk);
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(0, 10.0, 0.0), 0).result, RxResult::kAccepted);
  ASSERT_EQ(rx.health(kVd, 0), Health::kFresh);
  static_assert(kVd == 0, "the received message is the table's first");

  EXPECT_EQ(rx.configure(std::span<const app::RxSpec>{}), app::RxTableStatus::kEmpty);
  for (std::uint8_t i = 0; i < table.size(); ++i) EXPECT_EQ(rx.health(i, 0), Health::kInvalid) << int{i};
  EXPECT_EQ(rx.check(hf::vehicle_dynamics(1, 10.0, 0.0), kMs).result, RxResult::kUnknownId);
  // latctl's command id was an own id of the old configuration only: now it is just unknown.
  CanFrame command = hf::base(0x200, 4, 0);
  EXPECT_EQ(rx.check(command, kMs).result, RxResult::kUnknownId);
  EXPECT_FALSE(rx.relay_malfunction());
}

// A message of 64 bytes, the most a frame carries, is a table entry like any other.
TEST(RxTableLifecycle, AMessageOfSixtyFourBytesIsAccepted) {
  static constexpr MessageDesc kFd{0x40, false, 64, 10, kByte, {}};
  app::RxChecker rx;
  EXPECT_EQ(rx.configure(std::array<app::RxSpec, 1>{{{&kFd, 5}}}), app::RxTableStatus::kOk);
}

// A table replaced by a smaller one: a message it no longer has is gone from every answer, also when its slot held
// a received message, lost frames, a persistent E2E failure and a timeout.
TEST(RxTableLifecycle, AMessageNoLongerInTheTableIsGoneFromEveryAnswer) {
  static constexpr MessageDesc kA{0x10, false, 1, 10, kByte, {}};
  static constexpr MessageDesc kB{0x11, false, 1, 10, kByte, {}};
  // Toyota's sum in byte 1 over id, length and byte 0; a 4-bit counter in byte 0.
  static constexpr MessageDesc kSummed{
      0x30, false, 2,
      10,   kByte, {latctl::dbc::E2EProfile::kToyotaSum, 1, {0, 4, ByteOrder::kIntel, false, ValueType::kInteger}}};
  const auto summed = [](std::uint8_t counter, bool corrupt) {
    CanFrame f = hf::base(0x30, 2, 0);
    f.data[0] = counter & 0x0F;
    f.data[1] = static_cast<std::uint8_t>((0x00 + 0x30 + 2 + f.data[0] + (corrupt ? 1 : 0)) & 0xFF);
    return f;
  };
  app::RxChecker rx;
  ASSERT_EQ(rx.configure(std::array<app::RxSpec, 3>{{{&kA, 5}, {&kB, 5}, {&kSummed, 5}}}), app::RxTableStatus::kOk);
  ASSERT_EQ(rx.check(summed(0, false), 0).result, RxResult::kAccepted);
  ASSERT_EQ(rx.check(summed(2, false), kMs).result, RxResult::kAccepted);  // one frame lost
  for (int i = 0; i < 4; ++i) ASSERT_EQ(rx.check(summed(3, true), 2 * kMs).result, RxResult::kBadChecksum);
  rx.update(500 * kMs);  // and a timeout
  ASSERT_TRUE(rx.e2e_failed(2));
  ASSERT_GT(rx.e2e_score(2), 0U);
  ASSERT_EQ(rx.frames_lost(), 1U);
  ASSERT_EQ(rx.stats(2).timeouts, 1U);
  ASSERT_EQ(rx.health(2, 2 * kMs), Health::kFresh);

  ASSERT_EQ(rx.configure(std::array<app::RxSpec, 2>{{{&kA, 5}, {&kB, 5}}}), app::RxTableStatus::kOk);
  EXPECT_EQ(rx.health(2, 2 * kMs), Health::kInvalid);
  EXPECT_FALSE(rx.e2e_failed(2));
  EXPECT_EQ(rx.e2e_score(2), 0U);
  EXPECT_EQ(rx.timeout_ns(2), 0);
  EXPECT_EQ(rx.e2e_score_max(), 0U);
  EXPECT_EQ(rx.frames_lost(), 0U);
  EXPECT_EQ(rx.frames_rejected(), 0U);
  EXPECT_EQ(rx.check(summed(4, false), 3 * kMs).result, RxResult::kUnknownId);
  rx.update(600 * kMs);
  EXPECT_EQ(rx.health(0, 0), Health::kInvalid);
  EXPECT_EQ(rx.check(one_byte(0x10), 0).result, RxResult::kAccepted);
  EXPECT_EQ(rx.health(0, 0), Health::kFresh);
}

// reset() forgets every message, the first of the table included, and every count.
TEST(RxTableLifecycle, ResetForgetsEveryMessageFromTheFirstOn) {
  static constexpr MessageDesc kA{0x10, false, 1, 10, kByte, {}};
  static constexpr MessageDesc kB{0x11, false, 1, 10, kByte, {}};
  app::RxChecker rx;
  ASSERT_EQ(rx.configure(std::array<app::RxSpec, 2>{{{&kA, 5}, {&kB, 5}}}), app::RxTableStatus::kOk);
  ASSERT_EQ(rx.check(one_byte(0x10), 0).result, RxResult::kAccepted);
  ASSERT_EQ(rx.check(one_byte(0x11), 0).result, RxResult::kAccepted);
  rx.reset();
  EXPECT_EQ(rx.health(0, 0), Health::kInvalid);
  EXPECT_EQ(rx.health(1, 0), Health::kInvalid);
  EXPECT_EQ(rx.stats(0).by_result[static_cast<std::size_t>(RxResult::kAccepted)], 0U);
  EXPECT_EQ(rx.total(RxResult::kAccepted), 0U);
  EXPECT_EQ(rx.frames_checked(), 0U);
}

// The lookups at their limits: an 11-bit frame numbered 0x800 (one past the 11-bit space) is nobody's, even with a
// message 0 on the next bus; a 29-bit message is found at the first index of the table.
TEST(RxLookups, TheIdSpacesEndWhereTheyEndAndTheFirstEntryIsFound) {
  static constexpr MessageDesc kZero{0x000, false, 1, 10, kByte, {}};
  static constexpr MessageDesc kExt{0x10, true, 1, 10, kByte, {}};
  static constexpr MessageDesc kStd{0x10, false, 1, 10, kByte, {}};
  app::RxChecker rx;
  ASSERT_EQ(rx.configure(std::array<app::RxSpec, 3>{{{&kExt, 5, 0}, {&kStd, 5, 0}, {&kZero, 5, 1}}}),
            app::RxTableStatus::kOk);
  EXPECT_EQ(rx.index_of(0x10, true, 0), 0U);
  EXPECT_EQ(rx.index_of(0x10, false, 0), 1U);
  EXPECT_EQ(rx.index_of(0x000, false, 1), 2U);
  EXPECT_EQ(rx.index_of(0x800, false, 0), app::RxChecker::kNoMessage);
  EXPECT_EQ(rx.check(one_byte(0x800, 0), 0).result, RxResult::kUnknownId);
  EXPECT_EQ(rx.check(one_byte(0x10, 0, true), 0).result, RxResult::kAccepted);
  EXPECT_EQ(rx.health(0, 0), Health::kFresh);
}

// Own ids are the ones configured, no more: with one own id (0x200), a frame numbered 0 is only unknown.
TEST(RxLookups, OnlyTheConfiguredOwnIdsAreOwn) {
  static constexpr MessageDesc kA{0x10, false, 1, 10, kByte, {}};
  app::RxChecker rx;
  const std::array<std::uint32_t, 1> own{0x200};
  ASSERT_EQ(rx.configure(std::array<app::RxSpec, 1>{{{&kA, 5}}}, {}, own), app::RxTableStatus::kOk);
  EXPECT_EQ(rx.check(one_byte(0x000), 0).result, RxResult::kUnknownId);
  EXPECT_FALSE(rx.relay_malfunction());
  EXPECT_EQ(rx.check(one_byte(0x200), 0).result, RxResult::kOwnId);
  EXPECT_TRUE(rx.relay_malfunction());
}

// A frame arriving exactly its timeout after the last accepted one, with no cycle in between, is no gap: the
// sequence goes on and nothing is counted. One nanosecond later it is a gap, counted once.
TEST(RxArrival, AFrameExactlyItsTimeoutAfterTheLastIsNoGap) {
  app::RxChecker rx;
  ASSERT_EQ(rx.configure(app::latctl_rx_table()), app::RxTableStatus::kOk);
  const std::int64_t timeout = rx.timeout_ns(kVd);
  ASSERT_EQ(timeout, 50 * kMs);
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(0, 10.0, 0.0), 0).result, RxResult::kAccepted);
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(1, 10.0, 0.0), timeout).result, RxResult::kAccepted);
  rx.update(timeout);
  EXPECT_EQ(rx.health(kVd, timeout), Health::kFresh);
  EXPECT_EQ(rx.stats(kVd).timeouts, 0U);
  // Counter 1 -> 3 one nanosecond beyond the timeout: a gap, so the sequence restarts and nothing is lost.
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(3, 10.0, 0.0), 2 * timeout + 1).result, RxResult::kAccepted);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
  EXPECT_EQ(rx.stats(kVd).frames_lost, 0U);
  rx.update(2 * timeout + 1);
  EXPECT_EQ(rx.health(kVd, 2 * timeout + 1), Health::kStale);  // the cycle that sees the gap
}

// A gap judged on arrival is one timeout, however many frames arrive before the next cycle: a corrupt frame after
// the gap and the good one after it do not count it again.
TEST(RxArrival, AGapJudgedOnArrivalCountsOnceThroughTheFramesAfterIt) {
  app::RxChecker rx;
  ASSERT_EQ(rx.configure(app::latctl_rx_table()), app::RxTableStatus::kOk);
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(0, 10.0, 0.0), 0).result, RxResult::kAccepted);
  CanFrame bad = hf::vehicle_dynamics(1, 10.0, 0.0);
  bad.data[2] ^= 0x01;
  EXPECT_EQ(rx.check(bad, 100 * kMs).result, RxResult::kBadChecksum);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
  EXPECT_EQ(rx.check(hf::vehicle_dynamics(2, 10.0, 0.0), 110 * kMs).result, RxResult::kAccepted);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
  rx.update(110 * kMs);
  EXPECT_EQ(rx.stats(kVd).timeouts, 1U);
}

// With no lost frames tolerated, the good frame after 14 corrupt ones is 15 steps ahead of the last good one: the
// corrupt run widens the window by one step each up to the counter's whole turn less one, so it follows.
TEST(RxArrival, FourteenCorruptFramesWidenTheWindowToTheCountersLastStep) {
  app::RxChecker rx;
  app::RxCheckParams p;
  p.e2e_max_lost_frames = 0;
  ASSERT_EQ(rx.configure(app::latctl_rx_table(), p), app::RxTableStatus::kOk);
  std::int64_t t = 0;
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(0, 10.0, 0.0), t).result, RxResult::kAccepted);
  for (std::uint8_t c = 1; c <= 14; ++c) {
    CanFrame bad = hf::vehicle_dynamics(c, 10.0, 0.0);
    bad.data[2] ^= 0x01;
    ASSERT_EQ(rx.check(bad, t += 2 * kMs).result, RxResult::kBadChecksum) << int{c};
  }
  EXPECT_EQ(rx.check(hf::vehicle_dynamics(15, 10.0, 0.0), t += 2 * kMs).result, RxResult::kAccepted);
  EXPECT_EQ(rx.stats(kVd).frames_lost, 0U);
}

// The persistent E2E failure starts when the score reaches the threshold, not only beyond it: weight 5 and threshold
// 10 make the second corrupt frame the onset.
TEST(RxScores, TheFailureStartsWhenTheScoreReachesTheThreshold) {
  app::RxChecker rx;
  app::RxCheckParams p;
  p.e2e_error_weight = 5;
  p.e2e_threshold = 10;
  ASSERT_EQ(rx.configure(app::latctl_rx_table(), p), app::RxTableStatus::kOk);
  ASSERT_EQ(rx.check(hf::vehicle_dynamics(0, 10.0, 0.0), 0).result, RxResult::kAccepted);
  CanFrame bad = hf::vehicle_dynamics(1, 10.0, 0.0);
  bad.data[2] ^= 0x01;
  ASSERT_EQ(rx.check(bad, kMs).result, RxResult::kBadChecksum);
  EXPECT_FALSE(rx.e2e_failed(kVd));
  ASSERT_EQ(rx.check(bad, 2 * kMs).result, RxResult::kBadChecksum);
  EXPECT_EQ(rx.e2e_score(kVd), 10U);
  EXPECT_TRUE(rx.e2e_failed(kVd));
  EXPECT_EQ(rx.stats(kVd).e2e_failure_onsets, 1U);
}

// The highest E2E score over the table: 0 when nothing failed; the first message's when only it failed.
TEST(RxScores, TheHighestScoreIsZeroWithoutFailuresAndIncludesTheFirstMessage) {
  static constexpr MessageDesc kSummed{0x20, false, 2, 10, kByte, {latctl::dbc::E2EProfile::kToyotaSum, 1, {}}};
  static constexpr MessageDesc kPlain{0x21, false, 1, 10, kByte, {}};
  app::RxChecker rx;
  ASSERT_EQ(rx.configure(std::array<app::RxSpec, 2>{{{&kSummed, 5}, {&kPlain, 5}}}), app::RxTableStatus::kOk);
  EXPECT_EQ(rx.e2e_score_max(), 0U);
  ASSERT_EQ(rx.check(one_byte(0x21), 0).result, RxResult::kAccepted);
  EXPECT_EQ(rx.e2e_score_max(), 0U);
  CanFrame bad = hf::base(0x20, 2, 0);
  bad.data[1] = 0x00;  // the sum would be 0x20 + 0x00 + 2 + 0 = 0x22
  ASSERT_EQ(rx.check(bad, 0).result, RxResult::kBadChecksum);
  EXPECT_EQ(rx.e2e_score(0), app::RxCheckParams{}.e2e_error_weight);
  EXPECT_EQ(rx.e2e_score_max(), app::RxCheckParams{}.e2e_error_weight);
}

}  // namespace
