// The generated interface of dbc/latctl.dbc (built by CMake through `latctl-bootstrap dbc codegen`): it must
// describe the message table of docs/can-interface.md (typed in here from that page, not from the DBC), come from
// the current
// DBC bytes, encode hand-computed frames, saturate and report, and never allocate.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "latctl/dbc/codegen.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/lane_convention.hpp"
#include "latctl/dbc/latctl_messages.hpp"
#include "latctl/dbc/parser.hpp"
#include "latctl/hash/fnv1a64.hpp"
#include "reference_bits.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_paths.hpp"

namespace latctl::dbc {
namespace {

namespace li = latctl_if;

std::string read_dbc() {
  std::ifstream f(::latctl::test::source_dir() / "dbc" / "latctl.dbc", std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(LatctlInterface, GeneratedFromTheCurrentDbcBytes) { EXPECT_EQ(li::kSourceHash, hash::fnv1a64(read_dbc())); }

TEST(LatctlInterface, MessageTableOfTheInterfaceSpecification) {
  struct Row {
    const MessageDesc* desc;
    std::uint32_t id;
    std::uint32_t period_ms;
    bool e2e;
  };
  const Row rows[] = {
      {&li::VehicleDynamics::kDesc, 0x100, 10, true}, {&li::EpsStatus::kDesc, 0x110, 10, true},
      {&li::LkaRequest::kDesc, 0x120, 50, true},      {&li::LkaLeftLaneA::kDesc, 0x766, 50, false},
      {&li::LkaLeftLaneB::kDesc, 0x767, 50, false},   {&li::LkaRightLaneA::kDesc, 0x768, 50, false},
      {&li::LkaRightLaneB::kDesc, 0x769, 50, false},  {&li::SteeringCommand::kDesc, 0x200, 10, true},
      {&li::LatctlStatus::kDesc, 0x210, 10, false},   {&li::LatctlSafety::kDesc, 0x211, 10, false},
  };
  ASSERT_EQ(li::kMessages.size(), std::size(rows));
  for (const auto& r : rows) {
    EXPECT_EQ(r.desc->id, r.id);
    EXPECT_FALSE(r.desc->extended);
    EXPECT_LE(r.desc->length, 8);
    EXPECT_EQ(r.desc->cycle_time_ms, r.period_ms) << r.id;
    EXPECT_EQ(r.desc->e2e.profile != E2EProfile::kNone, r.e2e) << r.id;
    EXPECT_EQ(li::find_message(r.id, false), r.desc);
  }
  EXPECT_EQ(li::kTxIds, (std::array<std::uint32_t, 3>{0x200, 0x210, 0x211}));
  EXPECT_EQ(li::kRxIds, (std::array<std::uint32_t, 7>{0x100, 0x110, 0x120, 0x766, 0x767, 0x768, 0x769}));
  EXPECT_EQ(li::find_message(0x100, true), nullptr);
}

void expect_signal(const SignalDesc& s, unsigned start, unsigned len, bool is_signed, double factor, double offset) {
  EXPECT_EQ(s.layout.start_bit, start);
  EXPECT_EQ(s.layout.length, len);
  EXPECT_EQ(s.layout.order, ByteOrder::kIntel);
  EXPECT_EQ(s.layout.is_signed, is_signed);
  EXPECT_DOUBLE_EQ(s.factor, factor);
  EXPECT_DOUBLE_EQ(s.offset, offset);
}

// docs/can-interface.md: Lane A — type 0|4, quality 4|2, degree 6|2, C0 8|16 signed x1/256, C2 24|16 x9.765625e-7
// offset -0.031999023438, C3 40|16 x3.7252903e-9 offset -0.00012206658721, width 56|8 x0.01; Lane B — C1 0|16
// x1/1024 offset -31.9990234375, view range 16|15 x1/256, availability 31|1. All Intel.
TEST(LatctlInterface, LaneFramesKeepTheMobileyeLayout) {
  for (const auto* a : {&li::LkaLeftLaneA::kSignals, &li::LkaRightLaneA::kSignals}) {
    expect_signal((*a)[li::LkaLeftLaneA::kLaneType], 0, 4, false, 1, 0);
    expect_signal((*a)[li::LkaLeftLaneA::kQuality], 4, 2, false, 1, 0);
    expect_signal((*a)[li::LkaLeftLaneA::kModelDegree], 6, 2, false, 1, 0);
    expect_signal((*a)[li::LkaLeftLaneA::kPositionC0], 8, 16, true, 1.0 / 256, 0);
    expect_signal((*a)[li::LkaLeftLaneA::kCurvatureC2], 24, 16, false, 9.765625e-7, -0.031999023438);
    expect_signal((*a)[li::LkaLeftLaneA::kCurvatureDerivativeC3], 40, 16, false, 3.7252903e-9, -0.00012206658721);
    expect_signal((*a)[li::LkaLeftLaneA::kMarkingWidth], 56, 8, false, 0.01, 0);
  }
  for (const auto* b : {&li::LkaLeftLaneB::kSignals, &li::LkaRightLaneB::kSignals}) {
    expect_signal((*b)[li::LkaLeftLaneB::kHeadingAngleC1], 0, 16, false, 1.0 / 1024, -31.9990234375);
    expect_signal((*b)[li::LkaLeftLaneB::kViewRange], 16, 15, false, 1.0 / 256, 0);
    expect_signal((*b)[li::LkaLeftLaneB::kViewRangeAvailability], 31, 1, false, 1, 0);
  }
}

TEST(LatctlInterface, GeneratedTablesEqualTheRunTimeParseOfTheSameFile) {
  const Database db = parse_dbc(read_dbc(), "latctl.dbc");
  ASSERT_EQ(db.messages.size(), li::kMessages.size());
  for (std::size_t i = 0; i < db.messages.size(); ++i) {
    const Message& m = db.messages[i];
    const MessageDesc& d = *li::kMessages[i];
    EXPECT_EQ(m.id, d.id);
    EXPECT_EQ(m.length, d.length);
    ASSERT_EQ(m.signals.size(), d.signals.size());
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      const SignalDesc& a = m.signals[k].desc;
      const SignalDesc& b = d.signals[k];
      EXPECT_EQ(a.layout.start_bit, b.layout.start_bit);
      EXPECT_EQ(a.layout.length, b.layout.length);
      EXPECT_EQ(a.layout.is_signed, b.layout.is_signed);
      EXPECT_EQ(a.factor, b.factor);  // exact: the generator prints round-trip doubles
      EXPECT_EQ(a.offset, b.offset);
      EXPECT_EQ(a.minimum, b.minimum);
      EXPECT_EQ(a.maximum, b.maximum);
    }
    EXPECT_EQ(m.e2e.checksum_byte, d.e2e.checksum_byte);
  }
}

// STEERING_COMMAND, by hand: angle -12.3 deg -> raw -123 = 0xFF85 at bytes 2..3; STEER_REQUEST bit 12 and
// COUNTER 5 in byte 1 -> 0x15; CHECKSUM byte 0 = CRC over [0x00, 0x02 (id 0x200 LE), 0x15, 0x85, 0xFF].
TEST(LatctlInterface, SteeringCommandFrameByHand) {
  li::SteeringCommand cmd;
  cmd.steer_request = true;
  cmd.steer_angle_cmd_deg = -12.3;
  std::array<std::uint8_t, 4> p{};
  const EncodeReport r = encode(cmd, 5, p);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.saturated());
  EXPECT_EQ(p[1], 0x15);
  EXPECT_EQ(p[2], 0x85);
  EXPECT_EQ(p[3], 0xFF);
  EXPECT_EQ(p[0], test::reference_crc8_j1850({0x00, 0x02, 0x15, 0x85, 0xFF}));
  const E2ECheck c = verify_e2e(li::SteeringCommand::kDesc.e2e, li::SteeringCommand::kId, p);
  EXPECT_TRUE(c.checksum_ok);
  EXPECT_EQ(c.counter, 5);
  li::SteeringCommand back;
  EXPECT_TRUE(decode(p, back).ok());
  EXPECT_TRUE(back.steer_request);
  EXPECT_NEAR(back.steer_angle_cmd_deg, -12.3, 1e-9);
}

TEST(LatctlInterface, RangesCoverTheVehicleLimitsAndSaturateBeyond) {
  // Largest configured steering-wheel angle 500 deg (rajamani_sedan), rate 490 deg/s (lincoln_mkz).
  li::SteeringCommand cmd;
  std::array<std::uint8_t, 4> p{};
  for (double a : {-500.0, 500.0, 499.9, -0.1}) {
    cmd.steer_angle_cmd_deg = a;
    const EncodeReport r = encode(cmd, 0, p);
    EXPECT_TRUE(r.ok());
    EXPECT_FALSE(r.saturated()) << a;
    li::SteeringCommand back;
    ASSERT_TRUE(decode(p, back).ok());
    EXPECT_NEAR(back.steer_angle_cmd_deg, a, 0.05 + 1e-9);
  }
  cmd.steer_angle_cmd_deg = 2000.0;
  const EncodeReport r = encode(cmd, 0, p);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.saturated_mask, li::SteeringCommand::bit(li::SteeringCommand::kSteerAngleCmd));
  li::EpsStatus eps;
  eps.steer_angle_deg = -500.0;
  eps.steer_rate_deg_s = 490.0;
  eps.eps_state = li::EpsStatus::EpsState::kActive;
  std::array<std::uint8_t, 8> q{};
  EXPECT_FALSE(encode(eps, 1, q).saturated());
  li::EpsStatus eps_back;
  ASSERT_TRUE(decode(q, eps_back).ok());
  EXPECT_EQ(eps_back.eps_state, li::EpsStatus::EpsState::kActive);
  EXPECT_NEAR(eps_back.steer_rate_deg_s, 490.0, 1e-9);
}

TEST(LatctlInterface, NonFiniteCommandIsRefusedWholesale) {
  li::SteeringCommand cmd;
  cmd.steer_angle_cmd_deg = std::numeric_limits<double>::quiet_NaN();
  std::array<std::uint8_t, 4> p{};
  const EncodeReport r = encode(cmd, 0, p);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.failed_mask, li::SteeringCommand::bit(li::SteeringCommand::kSteerAngleCmd));
  EXPECT_FALSE(verify_e2e(li::SteeringCommand::kDesc.e2e, li::SteeringCommand::kId, p).checksum_ok);
}

TEST(LatctlInterface, DecodeFlagsLengthAndRange) {
  li::EpsStatus eps;
  const std::array<std::uint8_t, 8> state7{0, 0x70, 0, 0, 0, 0, 0, 0};  // EPS_STATE 12|4 = 7: beyond [0|3]
  const DecodeReport r = decode(state7, eps);
  EXPECT_TRUE(r.length_ok);
  EXPECT_EQ(r.out_of_range_mask, li::EpsStatus::bit(li::EpsStatus::kEpsState));
  const std::array<std::uint8_t, 7> short_frame{};
  EXPECT_FALSE(decode(short_frame, eps).length_ok);
  const std::array<std::uint8_t, 9> long_frame{};
  EXPECT_FALSE(decode(long_frame, eps).length_ok);
}

// A left line 1.75 m to the left (ISO 8855 y = +1.75) is C0 = -1.75 m on the Mobileye wire (y positive right):
// raw -1.75 * 256 = -448 = 0xFE40 in bytes 1..2.
TEST(LatctlInterface, LaneFrameCarriesTheMobileyeSign) {
  const LaneCoefficients iso{1.75, 0.01, 0.0005, 0.0};
  const LaneCoefficients me = iso8855_lane_to_mobileye(iso);
  li::LkaLeftLaneA a;
  a.position_c0_m = me.c0_m;
  a.curvature_c2_per_m = me.c2_per_m;
  a.curvature_derivative_c3_per_m2 = me.c3_per_m2;
  a.quality = 3;
  a.lane_type = li::LkaLeftLaneA::LaneType::kSolid;
  std::array<std::uint8_t, 8> p{};
  ASSERT_TRUE(encode(a, p).ok());
  EXPECT_EQ(p[1], 0x40);
  EXPECT_EQ(p[2], 0xFE);
  EXPECT_EQ(p[0], 0x31);  // type 1 | quality 3 << 4
  li::LkaLeftLaneA back;
  ASSERT_TRUE(decode(p, back).ok());
  const LaneCoefficients round = mobileye_lane_to_iso8855({back.position_c0_m, 0.0, back.curvature_c2_per_m, 0.0});
  EXPECT_NEAR(round.c0_m, 1.75, 1.0 / 512);
  EXPECT_NEAR(round.c2_per_m, 0.0005, 9.765625e-7);
  li::LkaLeftLaneB b;
  b.heading_angle_c1_rad = me.c1;
  b.view_range_m = 60.0;
  b.view_range_availability = true;
  std::array<std::uint8_t, 8> pb{};
  ASSERT_TRUE(encode(b, pb).ok());
  li::LkaLeftLaneB b_back;
  ASSERT_TRUE(decode(pb, b_back).ok());
  EXPECT_NEAR(-b_back.heading_angle_c1_rad, 0.01, 1.0 / 2048);
  EXPECT_NEAR(b_back.view_range_m, 60.0, 1.0 / 512);
}

TEST(LatctlInterface, EncodeAndDecodeNeverAllocate) {
  std::array<std::uint8_t, 8> p{};
  const std::size_t before = ::latctl::test::allocation_count();
  std::uint8_t counter = 0;
  for (int i = 0; i < 1000; ++i) {
    li::VehicleDynamics vd{};
    vd.vehicle_speed_mps = i * 0.03;
    vd.yaw_rate_rad_s = 0.001 * i;
    counter = next_counter(counter);
    static_cast<void>(encode(vd, counter, p));
    static_cast<void>(decode(p, vd));
    static_cast<void>(verify_e2e(li::VehicleDynamics::kDesc.e2e, li::VehicleDynamics::kId, p));
    li::LatctlStatus st{};
    st.mode = li::LatctlStatus::Mode::kActive;
    st.lateral_error_m = -0.01 * i;
    static_cast<void>(encode(st, p));
    static_cast<void>(decode(p, st));
  }
  EXPECT_EQ(::latctl::test::allocation_count(), before);
  // The counter itself works: one allocation is seen.
  auto* probe = new std::vector<int>(3);
  EXPECT_GE(::latctl::test::allocation_count(), before + 1);
  delete probe;
}

// docs/can-interface.md documents every message and signal of the DBC (so the page cannot silently fall behind).
TEST(LatctlInterface, DocumentationNamesEveryMessageAndSignal) {
  std::ifstream f(::latctl::test::source_dir() / "docs" / "can-interface.md");
  std::ostringstream s;
  s << f.rdbuf();
  const std::string doc = s.str();
  ASSERT_FALSE(doc.empty());
  const Database db = parse_dbc(read_dbc(), "latctl.dbc");
  for (const auto& m : db.messages) {
    EXPECT_NE(doc.find(m.name + " (0x"), std::string::npos) << m.name;
    for (const auto& sig : m.signals)
      EXPECT_NE(doc.find("| " + sig.name + " |"), std::string::npos) << m.name << "." << sig.name;
  }
}

constexpr bool compile_time_frame() {
  li::SteeringCommand c;
  c.steer_request = true;
  c.steer_angle_cmd_deg = 123.4;
  std::array<std::uint8_t, 4> p{};
  if (!encode(c, 7, p).ok()) return false;
  li::SteeringCommand back;
  return decode(p, back).ok() && back.steer_request &&
         verify_e2e(li::SteeringCommand::kDesc.e2e, li::SteeringCommand::kId, p).checksum_ok;
}
static_assert(compile_time_frame(), "the generated wrappers are usable in constant expressions");

}  // namespace
}  // namespace latctl::dbc
