// The RX table and its configuration: every table the checker cannot check as specified is refused with its own
// status, the names of results and statuses, own ids (relay malfunction), and ports on two buses.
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

TEST(RxTable, RejectsTablesItCannotCheck) {
  static constexpr std::array<latctl::dbc::SignalDesc, 1> kSig{
      {{{0, 8, latctl::dbc::ByteOrder::kIntel, false, latctl::dbc::ValueType::kInteger}}}};
  static constexpr latctl::dbc::MessageDesc kA{0x10, false, 1, 10, kSig, {}};
  static constexpr latctl::dbc::MessageDesc kNoPeriod{0x11, false, 1, 0, kSig, {}};
  static constexpr latctl::dbc::MessageDesc kBigId{0x800, false, 1, 10, kSig, {}};
  // E2E checksum byte outside a 1-byte payload.
  static constexpr latctl::dbc::MessageDesc kBadE2e{
      0x12,
      false,
      1,
      10,
      kSig,
      {latctl::dbc::E2EProfile::kCrc8J1850Counter4,
       3,
       {8, 4, latctl::dbc::ByteOrder::kIntel, false, latctl::dbc::ValueType::kInteger}}};
  app::RxChecker c;
  EXPECT_EQ(c.configure({}), app::RxTableStatus::kEmpty);
  const std::array<app::RxSpec, 2> dup{{{&kA, 5}, {&kA, 5}}};
  EXPECT_EQ(c.configure(dup), app::RxTableStatus::kDuplicateId);
  const std::array<app::RxSpec, 1> nop{{{&kNoPeriod, 5}}};
  EXPECT_EQ(c.configure(nop), app::RxTableStatus::kNoCycleTime);
  const std::array<app::RxSpec, 1> zero{{{&kA, 0}}};
  EXPECT_EQ(c.configure(zero), app::RxTableStatus::kBadTimeout);
  const std::array<app::RxSpec, 1> big{{{&kBigId, 5}}};
  EXPECT_EQ(c.configure(big), app::RxTableStatus::kBadId);
  const std::array<app::RxSpec, 1> e2e{{{&kBadE2e, 5}}};
  EXPECT_EQ(c.configure(e2e), app::RxTableStatus::kBadE2E);
  const std::array<app::RxSpec, 1> null{{{nullptr, 5}}};
  EXPECT_EQ(c.configure(null), app::RxTableStatus::kNullDesc);
  const std::array<app::RxSpec, 1> ok{{{&kA, 5}}};
  EXPECT_EQ(c.configure(ok, {0, 10}), app::RxTableStatus::kBadParams);
  // A failed configure leaves nothing behind: every frame is unknown.
  EXPECT_EQ(c.check(hf::base(0x10, 1, 0), 0).result, RxResult::kUnknownId);
  ASSERT_EQ(c.configure(ok), app::RxTableStatus::kOk);
  EXPECT_EQ(c.check(hf::base(0x10, 1, 0), 0).result, RxResult::kAccepted);
}

// The timeout judged exactly: VEHICLE_DYNAMICS (10 ms, 5 periods) at gaps of 4.9 periods is fresh on every cycle;
// The names the statistics and logs print: those of the result table in docs/firmware.md, one per result and
// table status, none shared, and "?" for a value outside the enumeration (a corrupted byte, not a new result).
TEST(RxNames, EveryResultAndTableStatusHasItsOwnName) {
  const std::array<std::pair<RxResult, std::string_view>, 12> documented{{
      {RxResult::kUnknownId, "unknown_id"},
      {RxResult::kErrorFrame, "error_frame"},
      {RxResult::kWrongFormat, "wrong_format"},
      {RxResult::kTruncated, "truncated"},
      {RxResult::kWrongDlc, "wrong_dlc"},
      {RxResult::kBadChecksum, "bad_checksum"},
      {RxResult::kCounterRepeated, "counter_repeated"},
      {RxResult::kCounterJump, "counter_jump"},
      {RxResult::kNotFinite, "not_finite"},
      {RxResult::kOutOfRange, "out_of_range"},
      {RxResult::kAccepted, "accepted"},
      {RxResult::kOwnId, "own_id"},
  }};
  for (const auto& [r, name] : documented) EXPECT_EQ(std::string_view(app::to_string(r)), name);
  std::set<std::string_view> results;
  for (std::size_t i = 0; i < app::kRxResultCount; ++i) {
    const std::string_view n = app::to_string(static_cast<RxResult>(i));
    EXPECT_NE(n, "?") << i;
    results.insert(n);
  }
  EXPECT_EQ(results.size(), app::kRxResultCount);
  EXPECT_EQ(std::string_view(app::to_string(RxResult::kCount)), "?");
  EXPECT_EQ(std::string_view(app::to_string(static_cast<RxResult>(200))), "?");

  EXPECT_EQ(std::string_view(app::to_string(app::RxTableStatus::kOk)), "ok");
  std::set<std::string_view> statuses;
  const auto last = static_cast<int>(app::RxTableStatus::kOwnIdInTable);
  for (int i = 0; i <= last; ++i) {
    const std::string_view n = app::to_string(static_cast<app::RxTableStatus>(i));
    EXPECT_NE(n, "?") << i;
    statuses.insert(n);
  }
  EXPECT_EQ(statuses.size(), static_cast<std::size_t>(last + 1));
  EXPECT_EQ(std::string_view(app::to_string(static_cast<app::RxTableStatus>(last + 1))), "?");
}

namespace rxt {
using latctl::dbc::ByteOrder;
using latctl::dbc::E2EProfile;
using latctl::dbc::MessageDesc;
using latctl::dbc::SignalDesc;
using latctl::dbc::ValueType;
inline constexpr std::array<SignalDesc, 1> kByte{{{{0, 8, ByteOrder::kIntel, false, ValueType::kInteger}}}};
// 17 distinct 1-byte messages, one more than kMaxRxMessages.
constexpr std::array<MessageDesc, 17> many() {
  std::array<MessageDesc, 17> m{};
  for (std::uint32_t i = 0; i < m.size(); ++i) m[i] = MessageDesc{0x20 + i, false, 1, 10, kByte, {}};
  return m;
}
inline constexpr std::array<MessageDesc, 17> kMany = many();
}  // namespace rxt

// Every table the checker could not check as specified is refused, each with its own status; what is allowed
// (an 11-bit and a 29-bit message of the same number, a 29-bit message numbered like an own 11-bit id) is not.
TEST(RxTable, RejectsEveryLimitItCannotHoldAndKeepsTheTwoIdSpacesApart) {
  using namespace rxt;
  static constexpr MessageDesc kStd{0x10, false, 1, 10, kByte, {}};
  static constexpr MessageDesc kExt{0x10, true, 1, 10, kByte, {}};
  static constexpr MessageDesc kExtMax{0x1FFFFFFF, true, 1, 10, kByte, {}};
  static constexpr MessageDesc kExtBig{0x20000000, true, 1, 10, kByte, {}};
  static constexpr MessageDesc kEmpty{0x11, false, 0, 10, kByte, {}};
  static constexpr MessageDesc kHuge{0x12, false, 65, 10, kByte, {}};
  static constexpr MessageDesc kExtOwn{0x200, true, 1, 10, kByte, {}};
  app::RxChecker c;

  std::array<app::RxSpec, 17> too_many{};
  for (std::size_t i = 0; i < too_many.size(); ++i) too_many[i] = {&kMany[i], 5};
  EXPECT_EQ(c.configure(too_many), app::RxTableStatus::kTooMany);
  EXPECT_EQ(c.configure(std::span(too_many).first(app::kMaxRxMessages)), app::RxTableStatus::kOk);

  const std::array<app::RxSpec, 1> one{{{&kStd, 5}}};
  EXPECT_EQ(c.configure(one, {3, 0}), app::RxTableStatus::kBadParams);
  EXPECT_EQ(c.configure(one, {0, 10}), app::RxTableStatus::kBadParams);
  EXPECT_EQ(c.configure(std::array<app::RxSpec, 1>{{{&kEmpty, 5}}}), app::RxTableStatus::kBadLength);
  EXPECT_EQ(c.configure(std::array<app::RxSpec, 1>{{{&kHuge, 5}}}), app::RxTableStatus::kBadLength);
  EXPECT_EQ(c.configure(std::array<app::RxSpec, 1>{{{&kExtBig, 5}}}), app::RxTableStatus::kBadId);
  EXPECT_EQ(c.configure(std::array<app::RxSpec, 1>{{{&kExtMax, 5}}}), app::RxTableStatus::kOk);

  // Own transmit ids: at most kMaxOwnTxIds, each an 11-bit id.
  const std::array<std::uint32_t, 9> nine{0x200, 0x201, 0x202, 0x203, 0x204, 0x205, 0x206, 0x207, 0x208};
  EXPECT_EQ(c.configure(one, {}, nine), app::RxTableStatus::kOwnIdInTable);
  EXPECT_EQ(c.configure(one, {}, std::span(nine).first(app::kMaxOwnTxIds)), app::RxTableStatus::kOk);
  const std::array<std::uint32_t, 1> wide{0x800};
  EXPECT_EQ(c.configure(one, {}, wide), app::RxTableStatus::kBadId);
  const std::array<std::uint32_t, 1> highest{0x7FF};
  EXPECT_EQ(c.configure(one, {}, highest), app::RxTableStatus::kOk);
  const std::array<std::uint32_t, 1> own{0x200};
  const std::array<app::RxSpec, 1> ext_own{{{&kExtOwn, 5}}};
  EXPECT_EQ(c.configure(ext_own, {}, own), app::RxTableStatus::kOk);

  // 0x10 as an 11-bit and as a 29-bit id are two messages, each found only in its own id space.
  const std::array<app::RxSpec, 2> both{{{&kStd, 5}, {&kExt, 5}}};
  ASSERT_EQ(c.configure(both), app::RxTableStatus::kOk);
  EXPECT_EQ(c.index_of(0x10, false), 0);
  EXPECT_EQ(c.index_of(0x10, true), 1);
  EXPECT_EQ(c.index_of(0x11, true), app::RxChecker::kNoMessage);
  CanFrame ext = hf::base(0x10, 1, 0);
  ext.extended = true;
  const auto v = c.check(ext, 0);
  EXPECT_EQ(v.result, RxResult::kAccepted);
  EXPECT_EQ(v.index, 1);
  EXPECT_EQ(c.health(1, 0), Health::kFresh);
  EXPECT_EQ(c.health(0, 0), Health::kInvalid);  // the 11-bit one was never received
  // A frame that claims 11 bits with a number only 29 bits can hold is no message of the table.
  EXPECT_EQ(c.check(hf::base(0x10 + 0x800, 1, 0), 0).result, RxResult::kUnknownId);
}

// A descriptor whose signal lies beyond its payload (a foreign table's error; configure() checks lengths, ids and
// E2E, not each signal) or has no bits at all never lets a frame through: it is judged truncated.
TEST(RxTable, ASignalNoPayloadOfTheMessageCanHoldRejectsEveryFrame) {
  using namespace rxt;
  static constexpr std::array<SignalDesc, 2> kBeyond{{{{0, 8, ByteOrder::kIntel, false, ValueType::kInteger}},
                                                      {{16, 8, ByteOrder::kIntel, false, ValueType::kInteger}}}};
  static constexpr std::array<SignalDesc, 1> kNoBits{{{{0, 0, ByteOrder::kIntel, false, ValueType::kInteger}}}};
  static constexpr MessageDesc kA{0x30, false, 2, 10, kBeyond, {}};
  static constexpr MessageDesc kB{0x31, false, 2, 10, kNoBits, {}};
  app::RxChecker c;
  const std::array<app::RxSpec, 2> t{{{&kA, 5}, {&kB, 5}}};
  ASSERT_EQ(c.configure(t), app::RxTableStatus::kOk);
  EXPECT_EQ(c.check(hf::base(0x30, 2, 0), 0).result, RxResult::kTruncated);
  EXPECT_EQ(c.check(hf::base(0x31, 2, 0), 0).result, RxResult::kTruncated);
  EXPECT_EQ(c.health(0, 0), Health::kInvalid);
  EXPECT_EQ(c.health(1, 0), Health::kInvalid);
}

TEST(RxOwnId, OurCommandIdOnTheBusIsARelayMalfunctionLatchedUntilReset) {
  app::RxChecker rx;
  const auto table = app::latctl_rx_table();
  ASSERT_EQ(rx.configure(table, {}, app::latctl_command_ids()), app::RxTableStatus::kOk);
  CanFrame f = hf::base(0x200, 4, 0);
  f.data = {0x00, 0x10, 0xE8, 0x03};  // request on, +100 deg
  EXPECT_FALSE(rx.relay_malfunction());
  // An 11-bit id that is neither received nor ours is only unknown.
  EXPECT_EQ(rx.check(hf::base(0x7FE, 4, 0), 0).result, RxResult::kUnknownId);
  EXPECT_FALSE(rx.relay_malfunction());
  EXPECT_EQ(rx.check(f, 0).result, RxResult::kOwnId);
  EXPECT_TRUE(rx.relay_malfunction());
  EXPECT_EQ(rx.check(hf::vehicle_dynamics(0, 10.0, 0.0), 1).result, RxResult::kAccepted);
  EXPECT_TRUE(rx.relay_malfunction());  // latched
  EXPECT_EQ(rx.frames_rejected(), 1U);
  rx.reset();
  EXPECT_FALSE(rx.relay_malfunction());
  // An own id that is also a receive id is a configuration error.
  const std::uint32_t clash[] = {0x100};
  EXPECT_EQ(rx.configure(table, {}, clash), app::RxTableStatus::kOwnIdInTable);
}

// A port on two buses: the same id on each is a different message; an id is known only on its own bus; own ids
// count only on bus 0 (where the command goes out). A Toyota-summed message with a 6-bit counter steps mod 64.
TEST(RxBuses, TheSameIdOnTwoBusesIsTwoMessagesAndOwnIdsCountOnBusZeroOnly) {
  static constexpr std::array<latctl::dbc::SignalDesc, 1> kSig{
      {{{0, 8, latctl::dbc::ByteOrder::kIntel, false, latctl::dbc::ValueType::kInteger}}}};
  // 0x2E4-like: COUNTER 6|6@0+ and Toyota's sum in the last of 5 bytes.
  static constexpr latctl::dbc::MessageDesc kPt{
      0x100,
      false,
      5,
      10,
      kSig,
      {latctl::dbc::E2EProfile::kToyotaSum,
       4,
       {6, 6, latctl::dbc::ByteOrder::kMotorola, false, latctl::dbc::ValueType::kInteger}}};
  static constexpr latctl::dbc::MessageDesc kCam{0x100, false, 1, 10, kSig, {}};
  app::RxChecker rx;
  const std::array<app::RxSpec, 2> table{{{&kPt, 5, 0}, {&kCam, 5, 1}}};
  const std::array<std::uint32_t, 1> own{0x2E4};
  ASSERT_EQ(rx.configure(table, {}, own), app::RxTableStatus::kOk);
  EXPECT_EQ(rx.index_of(0x100, false, 0), 0U);
  EXPECT_EQ(rx.index_of(0x100, false, 1), 1U);
  EXPECT_EQ(rx.index_of(0x101, false, 1), app::RxChecker::kNoMessage);

  const auto pt_frame = [](std::uint8_t counter) {
    CanFrame f;
    f.id = 0x100;
    f.len = 5;
    f.data[0] = static_cast<std::uint8_t>((counter & 0x3FU) << 1U);
    unsigned sum = 0x01 + 0x00 + 5 + f.data[0];  // id high + id low + length + bytes 0..3
    f.data[4] = static_cast<std::uint8_t>(sum & 0xFFU);
    return f;
  };
  std::int64_t t = 0;
  for (unsigned c = 60; c < 70; ++c) {  // 60..63, then 0..5: the wrap at 64 is a step, not a jump
    t += 10 * kMs;
    EXPECT_EQ(rx.check(pt_frame(static_cast<std::uint8_t>(c % 64)), t).result, RxResult::kAccepted) << c;
  }
  t += 10 * kMs;
  EXPECT_EQ(rx.check(pt_frame(7), t).result, RxResult::kAccepted);  // 5 -> 7: one lost, within the tolerance
  t += 10 * kMs;
  EXPECT_EQ(rx.check(pt_frame(10), t).result, RxResult::kCounterJump);  // 7 -> 10: two lost
  CanFrame bad = pt_frame(11);
  bad.data[4] ^= 1U;
  EXPECT_EQ(rx.check(bad, t + kMs).result, RxResult::kBadChecksum);

  CanFrame cam;
  cam.id = 0x100;
  cam.len = 1;
  cam.bus = 1;
  EXPECT_EQ(rx.check(cam, t).result, RxResult::kAccepted);  // no E2E on the camera's 0x100
  EXPECT_EQ(rx.stats(1).by_result[0], 1U);

  CanFrame own_on_cam;
  own_on_cam.id = 0x2E4;
  own_on_cam.len = 5;
  own_on_cam.bus = 1;
  EXPECT_EQ(rx.check(own_on_cam, t).result, RxResult::kUnknownId);
  EXPECT_FALSE(rx.relay_malfunction());
  own_on_cam.bus = 0;
  EXPECT_EQ(rx.check(own_on_cam, t).result, RxResult::kOwnId);
  EXPECT_TRUE(rx.relay_malfunction());

  const std::array<app::RxSpec, 1> bad_bus{{{&kCam, 5, 2}}};
  EXPECT_EQ(rx.configure(bad_bus), app::RxTableStatus::kBadBus);
}

// The lookups of a two-bus table at their edges: an own id may be a message of the camera bus (the command goes out
// on bus 0 only); a 29-bit id is known only on its own bus; a bus index beyond the table's is nobody's.
TEST(RxBuses, LookupsKeepToTheirBusAndOwnIdsMayBeCameraMessages) {
  static constexpr std::array<latctl::dbc::SignalDesc, 1> kSig{
      {{{0, 8, latctl::dbc::ByteOrder::kIntel, false, latctl::dbc::ValueType::kInteger}}}};
  static constexpr latctl::dbc::MessageDesc kCamStd{0x2E4, false, 1, 10, kSig, {}};
  static constexpr latctl::dbc::MessageDesc kCamExt{0x18DAF110, true, 1, 10, kSig, {}};
  app::RxChecker rx;
  const std::array<app::RxSpec, 2> table{{{&kCamStd, 5, 1}, {&kCamExt, 5, 1}}};
  const std::array<std::uint32_t, 1> own{0x2E4};
  ASSERT_EQ(rx.configure(table, {}, own), app::RxTableStatus::kOk);
  EXPECT_EQ(rx.index_of(0x2E4, false, 1), 0U);
  EXPECT_EQ(rx.index_of(0x18DAF110, true, 1), 1U);
  EXPECT_EQ(rx.index_of(0x18DAF110, true, 0), app::RxChecker::kNoMessage);
  EXPECT_EQ(rx.index_of(0x2E4, false, app::kMaxBuses), app::RxChecker::kNoMessage);
  CanFrame f;
  f.id = 0x18DAF110;
  f.extended = true;
  f.len = 1;
  f.bus = 1;
  EXPECT_EQ(rx.check(f, 0).result, RxResult::kAccepted);
  f.bus = 0;
  EXPECT_EQ(rx.check(f, 0).result, RxResult::kUnknownId);
  f.bus = app::kMaxBuses;  // a frame from a bus the node does not have
  EXPECT_EQ(rx.check(f, 0).result, RxResult::kUnknownId);
}

// A Toyota-summed message without a counter (EPS_STATUS on the TNGA-K matrix): the sum alone decides; a corrupt
// frame is rejected and the good one after it accepted, with no sequence to follow.
TEST(RxBuses, AToyotaSumWithoutACounterChecksTheSumOnly) {
  static constexpr std::array<latctl::dbc::SignalDesc, 1> kSig{
      {{{24, 8, latctl::dbc::ByteOrder::kIntel, false, latctl::dbc::ValueType::kInteger}}}};
  static constexpr latctl::dbc::MessageDesc kEps{0x262, false, 5,
                                                 20,    kSig,  {latctl::dbc::E2EProfile::kToyotaSum, 4, {}}};
  app::RxChecker rx;
  const std::array<app::RxSpec, 1> table{{{&kEps, 5, 0}}};
  ASSERT_EQ(rx.configure(table), app::RxTableStatus::kOk);
  CanFrame f;
  f.id = 0x262;
  f.len = 5;
  f.data = {0x00, 0x00, 0x00, 0x02, 0x6B};  // a frame of the RAV4 recording
  std::int64_t t = 0;
  EXPECT_EQ(rx.check(f, t += 20 * kMs).result, RxResult::kAccepted);
  EXPECT_EQ(rx.check(f, t += 20 * kMs).result, RxResult::kAccepted);  // the same bytes again: no counter to repeat
  CanFrame bad = f;
  bad.data[4] = 0x6C;
  EXPECT_EQ(rx.check(bad, t += 20 * kMs).result, RxResult::kBadChecksum);
  EXPECT_EQ(rx.check(f, t += 20 * kMs).result, RxResult::kAccepted);
  EXPECT_EQ(rx.e2e_score(0), 2U);  // +3 for the bad one, -1 for the good one after it
}

}  // namespace
