// CRC-8/SAE-J1850 and the 4-bit counter: the published check value, a bitwise reference, error detection,
// and counter continuity.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "latctl/dbc/e2e.hpp"
#include "reference_bits.hpp"

namespace latctl::dbc {
namespace {

constexpr E2EDesc kProfile{E2EProfile::kCrc8J1850Counter4, 0,
                           SignalLayout{8, 4, ByteOrder::kIntel, false, ValueType::kInteger}};

TEST(Crc8J1850, CheckValueOf123456789Is0x4B) {
  constexpr std::string_view s = "123456789";
  std::vector<std::uint8_t> bytes(s.begin(), s.end());
  EXPECT_EQ(crc8_sae_j1850(bytes), 0x4B);
  EXPECT_EQ(test::reference_crc8_j1850(bytes), 0x4B);  // the reference agrees with the catalogue too
}

TEST(Crc8J1850, TableDrivenEqualsBitwiseReference) {
  std::vector<std::uint8_t> bytes;
  for (int n = 0; n < 300; ++n) {
    bytes.push_back(static_cast<std::uint8_t>(n * 37 + 11));
    EXPECT_EQ(crc8_sae_j1850(bytes), test::reference_crc8_j1850(bytes)) << n;
  }
}

TEST(LatctlChecksum, CoversIdLittleEndianThenPayloadWithoutTheChecksumByte) {
  // STEERING_COMMAND-like payload: id 0x200 -> data id bytes 0x00, 0x02.
  std::vector<std::uint8_t> payload{0xEE, 0x15, 0x85, 0xFF};
  const std::uint8_t expected = test::reference_crc8_j1850({0x00, 0x02, 0x15, 0x85, 0xFF});
  EXPECT_EQ(latctl_checksum(0x200, payload, 0), expected);
  // The checksum byte's own content does not matter.
  payload[0] = 0x00;
  EXPECT_EQ(latctl_checksum(0x200, payload, 0), expected);
  // The id does: 0x201 gives another CRC.
  EXPECT_NE(latctl_checksum(0x201, payload, 0), expected);
}

TEST(LatctlE2E, FillWritesCounterAndChecksumVerifyAcceptsIt) {
  std::array<std::uint8_t, 8> p{0, 0, 0x34, 0x12, 0, 0, 0, 0};
  ASSERT_TRUE(fill_e2e(kProfile, 0x100, 19, p));  // 19 mod 16 = 3
  EXPECT_EQ(p[1] & 0x0F, 3);
  EXPECT_EQ(p[0], test::reference_crc8_j1850({0x00, 0x01, p[1], 0x34, 0x12, 0, 0, 0, 0}));
  const E2ECheck c = verify_e2e(kProfile, 0x100, p);
  EXPECT_TRUE(c.usable);
  EXPECT_TRUE(c.checksum_ok);
  EXPECT_EQ(c.counter, 3);
}

TEST(LatctlE2E, EverySingleBitFlipIsDetected) {
  std::array<std::uint8_t, 8> p{0, 0, 0x01, 0x80, 0x55, 0xAA, 0x0F, 0xF0};
  ASSERT_TRUE(fill_e2e(kProfile, 0x110, 9, p));
  for (std::size_t bit = 0; bit < 64; ++bit) {
    auto q = p;
    q[bit / 8] = static_cast<std::uint8_t>(q[bit / 8] ^ (1U << (bit % 8)));
    EXPECT_FALSE(verify_e2e(kProfile, 0x110, q).checksum_ok) << bit;
  }
  EXPECT_FALSE(verify_e2e(kProfile, 0x111, p).checksum_ok);  // same bytes, other id
}

TEST(LatctlE2E, UnusableDescriptorsAreRefusedNotApplied) {
  std::array<std::uint8_t, 2> p{0x12, 0x34};
  E2EDesc overlapping = kProfile;
  overlapping.counter.start_bit = 4;  // counter inside the checksum byte
  EXPECT_FALSE(fill_e2e(overlapping, 0x100, 1, p));
  EXPECT_EQ(p, (std::array<std::uint8_t, 2>{0x12, 0x34}));
  E2EDesc outside = kProfile;
  outside.checksum_byte = 2;
  // A 2-byte payload inside a larger buffer: GCC 12 at -O3 otherwise reports the (unreachable) checksum read past
  // a 2-byte object as -Warray-bounds. The payload verify_e2e sees is still the 2 bytes.
  const std::array<std::uint8_t, 8> buffer{0x12, 0x34};
  EXPECT_FALSE(verify_e2e(outside, 0x100, std::span<const std::uint8_t>(buffer.data(), 2)).usable);
  std::array<std::uint8_t, 1> too_short{0};
  EXPECT_FALSE(verify_e2e(kProfile, 0x100, too_short).usable);
}

// A message without E2E protection has nothing to verify: every payload is usable and passes, counter 0.
TEST(LatctlE2E, AMessageWithoutAProfileAlwaysPasses) {
  const E2EDesc none{};
  ASSERT_EQ(none.profile, E2EProfile::kNone);
  std::array<std::uint8_t, 3> p{0xFF, 0x00, 0xA5};
  const E2ECheck c = verify_e2e(none, 0x766, p);
  EXPECT_TRUE(c.usable);
  EXPECT_TRUE(c.checksum_ok);
  EXPECT_EQ(c.counter, 0);
}

// The counter must be a 4-bit unsigned integer that some payload can hold: a signed, a floating-point or an
// unplaceable counter (start bit 600, beyond the 64 bytes of the largest CAN FD payload) makes the descriptor
// unusable, and neither fill_e2e nor verify_e2e touches or trusts the payload.
TEST(LatctlE2E, ACounterThatIsNotAFourBitUnsignedIntegerInsideThePayloadIsRefused) {
  ASSERT_TRUE(e2e_is_valid(kProfile, 2));
  E2EDesc is_signed = kProfile;
  is_signed.counter.is_signed = true;
  E2EDesc is_float = kProfile;
  is_float.counter.value_type = ValueType::kFloat32;
  E2EDesc nowhere = kProfile;
  nowhere.counter.start_bit = 600;
  E2EDesc three_bits = kProfile;
  three_bits.counter.length = 3;
  for (const E2EDesc& e : {is_signed, is_float, nowhere, three_bits}) {
    EXPECT_FALSE(e2e_is_valid(e, 64));
    std::array<std::uint8_t, 2> p{0x12, 0x34};
    EXPECT_FALSE(fill_e2e(e, 0x100, 1, p));
    EXPECT_EQ(p, (std::array<std::uint8_t, 2>{0x12, 0x34}));
    EXPECT_FALSE(verify_e2e(e, 0x100, p).usable);
    EXPECT_FALSE(verify_e2e(e, 0x100, p).checksum_ok);
  }
}

// Filling a message without a profile succeeds and leaves every byte as the signals were packed.
TEST(LatctlE2E, FillingAMessageWithoutAProfileChangesNothing) {
  const E2EDesc none{};
  std::array<std::uint8_t, 3> p{0xFF, 0x00, 0xA5};
  EXPECT_TRUE(fill_e2e(none, 0x766, 7, p));
  EXPECT_EQ(p, (std::array<std::uint8_t, 3>{0xFF, 0x00, 0xA5}));
}

TEST(Counter, StepsPlusOneModSixteen) {
  EXPECT_TRUE(counter_follows(0, 1));
  EXPECT_TRUE(counter_follows(14, 15));
  EXPECT_TRUE(counter_follows(15, 0));
  EXPECT_FALSE(counter_follows(3, 3));  // repeated
  EXPECT_FALSE(counter_follows(3, 5));  // jumped
  EXPECT_FALSE(counter_follows(0, 15));
  EXPECT_EQ(next_counter(15), 0);
}

static_assert(crc8_sae_j1850(std::array<std::uint8_t, 9>{'1', '2', '3', '4', '5', '6', '7', '8', '9'}) == 0x4B);

// Toyota's byte sum on frames of the real RAV4 recording (comma2k19, can0), added up here by hand:
//   KINEMATICS 0x024, 8 bytes 01 FE 01 D5 41 F9 80 | BB: 0x00 + 0x24 + 8 + (1 + 254 + 1 + 213 + 65 + 249 + 128)
//     = 36 + 8 + 911 = 955 = 0x3BB -> 0xBB
//   EPS_STATUS 0x262, 5 bytes 00 00 00 02 | 6B: 0x02 + 0x62 + 5 + 2 = 107 = 0x6B
TEST(ToyotaChecksum, RealFramesOfTheRav4Recording) {
  const std::array<std::uint8_t, 8> kin{0x01, 0xFE, 0x01, 0xD5, 0x41, 0xF9, 0x80, 0xBB};
  EXPECT_EQ(toyota_checksum(0x024, kin, 7), 0xBB);
  const std::array<std::uint8_t, 5> eps{0x00, 0x00, 0x00, 0x02, 0x6B};
  EXPECT_EQ(toyota_checksum(0x262, eps, 4), 0x6B);
  const E2EDesc toyota{E2EProfile::kToyotaSum, 7, SignalLayout{}};
  const E2ECheck c = verify_e2e(toyota, 0x024, kin);
  EXPECT_TRUE(c.usable && c.checksum_ok);
  EXPECT_FALSE(has_counter(toyota));
  EXPECT_EQ(counter_modulus(toyota), 1U);
  std::array<std::uint8_t, 8> flipped = kin;
  flipped[3] ^= 0x10;
  EXPECT_FALSE(verify_e2e(toyota, 0x024, flipped).checksum_ok);
  EXPECT_FALSE(verify_e2e(toyota, 0x025, kin).checksum_ok);  // the id is part of the sum
}

// A 6-bit counter (STEERING_LKA's COUNTER 6|6@0+: Motorola, bits 6..1 of byte 0) steps mod 64; the checksum is the
// last byte and nothing else may be.
TEST(ToyotaChecksum, ACounterOfSixBitsStepsModulo64AndTheChecksumIsTheLastByte) {
  const E2EDesc lka{E2EProfile::kToyotaSum, 4, SignalLayout{6, 6, ByteOrder::kMotorola, false, ValueType::kInteger}};
  EXPECT_TRUE(has_counter(lka));
  EXPECT_EQ(counter_modulus(lka), 64U);
  std::array<std::uint8_t, 5> p{0x81, 0x00, 0x00, 0x00, 0x00};  // SET_ME_1 (bit 7) and STEER_REQUEST (bit 0)
  ASSERT_TRUE(fill_e2e(lka, 0x2E4, 70, p));                     // 70 mod 64 = 6 -> bits 6..1 = 000110
  EXPECT_EQ(p[0], 0x81 | (6U << 1U));
  // 0x02 + 0xE4 + 5 + 0x8D = 2 + 228 + 5 + 141 = 376 = 0x178 -> 0x78
  EXPECT_EQ(p[4], 0x78);
  const E2ECheck c = verify_e2e(lka, 0x2E4, p);
  EXPECT_TRUE(c.usable && c.checksum_ok);
  EXPECT_EQ(c.counter, 6U);
  const E2EDesc not_last{E2EProfile::kToyotaSum, 3, SignalLayout{}};
  EXPECT_FALSE(e2e_is_valid(not_last, 5));
  const E2EDesc too_wide{E2EProfile::kToyotaSum, 4,
                         SignalLayout{15, 9, ByteOrder::kMotorola, false, ValueType::kInteger}};
  EXPECT_FALSE(e2e_is_valid(too_wide, 5));
  const E2EDesc on_checksum{E2EProfile::kToyotaSum, 4,
                            SignalLayout{39, 4, ByteOrder::kMotorola, false, ValueType::kInteger}};
  EXPECT_FALSE(e2e_is_valid(on_checksum, 5));
  // A counter wider than a byte is refused, and its modulus stays defined (1, no counter to follow), not 2^9.
  EXPECT_TRUE(has_counter(too_wide));
  EXPECT_EQ(counter_modulus(too_wide), 1U);
}

// Filling a Toyota message without a counter (EPS_STATUS) writes the sum into the last byte and nothing else: the
// counter argument has nowhere to go. The result is the recording's frame.
TEST(ToyotaChecksum, FillingWithoutACounterWritesOnlyTheSum) {
  const E2EDesc eps_status{E2EProfile::kToyotaSum, 4, SignalLayout{}};
  std::array<std::uint8_t, 5> p{0x00, 0x00, 0x00, 0x02, 0x00};
  ASSERT_TRUE(fill_e2e(eps_status, 0x262, 9, p));
  EXPECT_EQ(p, (std::array<std::uint8_t, 5>{0x00, 0x00, 0x00, 0x02, 0x6B}));
}

// Which descriptors carry a counter, and its modulus: none without a profile, 16 for latctl's, 2^bits for a
// Toyota counter, none for a Toyota message without one.
TEST(E2EProfiles, OnlyTheLatctlProfileAndAToyotaCounterAreCounted) {
  EXPECT_FALSE(has_counter(E2EDesc{}));
  EXPECT_EQ(counter_modulus(E2EDesc{}), 1U);
  EXPECT_TRUE(has_counter(kProfile));
  EXPECT_EQ(counter_modulus(kProfile), 16U);
  const E2EDesc two_bits{E2EProfile::kToyotaSum, 7, SignalLayout{0, 2, ByteOrder::kIntel, false, ValueType::kInteger}};
  EXPECT_TRUE(has_counter(two_bits));
  EXPECT_EQ(counter_modulus(two_bits), 4U);
  // The edges of a Toyota counter's width: one bit toggles (modulus 2), a whole byte wraps at 256.
  const E2EDesc one_bit{E2EProfile::kToyotaSum, 7, SignalLayout{0, 1, ByteOrder::kIntel, false, ValueType::kInteger}};
  EXPECT_TRUE(has_counter(one_bit));
  EXPECT_EQ(counter_modulus(one_bit), 2U);
  const E2EDesc eight_bits{E2EProfile::kToyotaSum, 7,
                           SignalLayout{0, 8, ByteOrder::kIntel, false, ValueType::kInteger}};
  EXPECT_TRUE(has_counter(eight_bits));
  EXPECT_EQ(counter_modulus(eight_bits), 256U);
  EXPECT_TRUE(e2e_is_valid(eight_bits, 8));
}

// A counter that reaches into the checksum byte is refused whichever of its bits does: only its higher bits (an
// Intel counter at bits 52..59 of an 8-byte message, its low half in byte 6), or only its lowest (a Motorola counter
// from bit 48, byte 6 bit 0, down to byte 7 bit 7).
TEST(E2EProfiles, ACounterOverlappingTheChecksumByteInAnyBitIsRefused) {
  const E2EDesc high{E2EProfile::kToyotaSum, 7, SignalLayout{52, 8, ByteOrder::kIntel, false, ValueType::kInteger}};
  EXPECT_FALSE(e2e_is_valid(high, 8));
  const E2EDesc low{E2EProfile::kToyotaSum, 7, SignalLayout{48, 2, ByteOrder::kMotorola, false, ValueType::kInteger}};
  EXPECT_FALSE(e2e_is_valid(low, 8));
  // Each one bit further away fits.
  const E2EDesc high_ok{E2EProfile::kToyotaSum, 7, SignalLayout{48, 8, ByteOrder::kIntel, false, ValueType::kInteger}};
  EXPECT_TRUE(e2e_is_valid(high_ok, 8));
  const E2EDesc low_ok{E2EProfile::kToyotaSum, 7,
                       SignalLayout{49, 2, ByteOrder::kMotorola, false, ValueType::kInteger}};
  EXPECT_TRUE(e2e_is_valid(low_ok, 8));
}

// The latctl checksum over a message whose checksum byte is not the first: the CRC covers the id, then every other
// byte in order, byte 0 included.
TEST(LatctlChecksum, AChecksumByteElsewhereLeavesEveryOtherByteInTheCrc) {
  const std::vector<std::uint8_t> payload{0x5A, 0x15, 0x85, 0x00, 0x3C};
  EXPECT_EQ(latctl_checksum(0x123, payload, 3), test::reference_crc8_j1850({0x23, 0x01, 0x5A, 0x15, 0x85, 0x3C}));
  std::vector<std::uint8_t> other = payload;
  other[0] ^= 0x01;
  EXPECT_NE(latctl_checksum(0x123, other, 3), latctl_checksum(0x123, payload, 3));
}

}  // namespace
}  // namespace latctl::dbc
