// The pack/unpack engine against hand-computed frames, the per-bit reference of reference_bits.hpp, and the
// RAV4 frames whose decoded values SOURCES.md documents.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "latctl/dbc/codec.hpp"
#include "reference_bits.hpp"

namespace latctl::dbc {
namespace {

SignalDesc sig(std::uint16_t start, std::uint8_t len, ByteOrder order, bool is_signed, double factor = 1.0,
               double offset = 0.0, double min = 0.0, double max = 0.0, ValueType type = ValueType::kInteger) {
  return SignalDesc{SignalLayout{start, len, order, is_signed, type}, factor, offset, min, max};
}

TEST(CodecBits, IntelAndMotorolaMatchThePerBitReferenceForEveryLayout) {
  std::mt19937_64 rng(20261213);
  for (int order = 0; order < 2; ++order) {
    const bool motorola = order == 1;
    for (unsigned len = 1; len <= 64; ++len) {
      for (unsigned start = 0; start < 128; ++start) {
        const SignalLayout l{static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(len),
                             motorola ? ByteOrder::kMotorola : ByteOrder::kIntel, false, ValueType::kInteger};
        const std::size_t need = bytes_needed(l);
        // Reference bytes needed: the highest byte any of the signal's frame bits lands in.
        unsigned max_byte = 0;
        bool fits = true;
        for (unsigned b : test::msb_first_positions(start, len, motorola)) {
          if (b >= 8 * 64) fits = false;
          max_byte = std::max(max_byte, b / 8);
        }
        if (!fits) {
          EXPECT_EQ(need, 0U) << start << "|" << len << "@" << !motorola;
          continue;
        }
        ASSERT_EQ(need, max_byte + 1U) << start << "|" << len << "@" << !motorola;
        std::vector<std::uint8_t> frame(need);
        for (auto& b : frame) b = static_cast<std::uint8_t>(rng());
        EXPECT_EQ(extract_bits(l, frame), test::reference_extract(frame, start, len, motorola))
            << start << "|" << len << "@" << !motorola;
        const std::uint64_t raw = rng() & (len == 64 ? ~0ULL : ((1ULL << len) - 1));
        std::vector<std::uint8_t> mine = frame;
        std::vector<std::uint8_t> ref = frame;
        insert_bits(l, raw, mine);
        test::reference_insert(ref, start, len, motorola, raw);
        EXPECT_EQ(mine, ref) << "insert " << start << "|" << len << "@" << !motorola;
      }
    }
  }
}

TEST(CodecBits, InsertTouchesOnlyTheSignalsBits) {
  const SignalLayout l{13, 11, ByteOrder::kMotorola, false, ValueType::kInteger};
  std::vector<std::uint8_t> frame(8, 0xFF);
  insert_bits(l, 0, frame);
  // Motorola 13|11: MSB at bit 13 (byte 1 bit 5), bits 13..8 (6), then byte 2 bits 7..3 (5).
  EXPECT_EQ(frame, (std::vector<std::uint8_t>{0xFF, 0xC0, 0x07, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

// cantools' motohawk.dbc: Temperature 0|12@0- (0.01,250), AverageRadius 6|6@0+ (0.1,0), Enable 7|1@0+.
// By hand for Temperature 250.55, AverageRadius 3.2, Enable 1: Enable -> byte0 bit7; AverageRadius raw 32 =
// 100000b at byte0 bits 6..1 -> byte0 = 0xC0; Temperature raw 55 = 0000 0011 0111b: MSB at byte0 bit0 (0),
// next 8 bits in byte1 (0x06), last 3 bits in byte2 bits 7..5 (111b -> 0xE0). The cantools README shows the
// same c0 06 e0 00 00 00 00 00.
TEST(CodecMotorola, MotohawkExampleByHand) {
  const SignalDesc temperature = sig(0, 12, ByteOrder::kMotorola, true, 0.01, 250, 229.52, 270.47);
  const SignalDesc radius = sig(6, 6, ByteOrder::kMotorola, false, 0.1, 0, 0, 5);
  const SignalDesc enable = sig(7, 1, ByteOrder::kMotorola, false);
  std::vector<std::uint8_t> frame(8, 0);
  EXPECT_TRUE(encode_signal(temperature, 250.55, frame).ok());
  EXPECT_TRUE(encode_signal(radius, 3.2, frame).ok());
  EXPECT_TRUE(encode_signal(enable, 1.0, frame).ok());
  EXPECT_EQ(frame, (std::vector<std::uint8_t>{0xC0, 0x06, 0xE0, 0, 0, 0, 0, 0}));
  EXPECT_NEAR(decode_signal(temperature, frame).value, 250.55, 1e-9);
  EXPECT_NEAR(decode_signal(radius, frame).value, 3.2, 1e-12);
  EXPECT_EQ(decode_signal(enable, frame).value, 1.0);
  // A negative Temperature: raw -10 = 0xFF6 = 1111 1111 0110b: byte0 bit0 = 1, byte1 = 1111 1110b, byte2 = 110b << 5.
  std::vector<std::uint8_t> neg(8, 0);
  ASSERT_TRUE(encode_signal(temperature, 249.9, neg).ok());
  EXPECT_EQ(neg[0], 0x01);
  EXPECT_EQ(neg[1], 0xFE);
  EXPECT_EQ(neg[2] & 0xE0, 0xC0);
  EXPECT_NEAR(decode_signal(temperature, neg).value, 249.9, 1e-9);
}

// Real frames of the RAV4 log (SOURCES.md: STEER_ANGLE 3|12@0- x1.5, STEER_FRACTION 39|4@0- x0.1,
// WHEEL_SPEED_* 15-bit Motorola x0.01 -67.67 km/h). Values worked out by hand from the bytes.
TEST(CodecMotorola, Rav4SteerAngleSensorFrame) {
  const std::vector<std::uint8_t> f{0x00, 0x00, 0x10, 0x00, 0xC0, 0x00, 0x00, 0xFD};  // 025#00001000C00000FD
  const SignalDesc angle = sig(3, 12, ByteOrder::kMotorola, true, 1.5, 0, -500, 500);
  const SignalDesc fraction = sig(39, 4, ByteOrder::kMotorola, true, 0.1, 0, -0.7, 0.7);
  EXPECT_EQ(decode_signal(angle, f).value, 0.0);
  // byte4 = 0xC0: bits 7..4 = 1100b = -4 -> -0.4 deg, the truth CSV's first steering angle.
  EXPECT_NEAR(decode_signal(fraction, f).value, -0.4, 1e-12);
  // STEER_ANGLE = -1.5 deg * 3: raw -3 = 0xFFD: byte0 bits 3..0 = 0xF, byte1 = 0xFD.
  const std::vector<std::uint8_t> g{0x0F, 0xFD, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(decode_signal(angle, g).value, -4.5);
}

TEST(CodecMotorola, Rav4WheelSpeedsFrame) {
  const std::vector<std::uint8_t> f{0x25, 0xB5, 0x25, 0xB5, 0x25, 0xA0, 0x25, 0x8D};  // 0AA#25B525B525A0258D
  const SignalDesc fr = sig(6, 15, ByteOrder::kMotorola, false, 0.01, -67.67);
  const SignalDesc rl = sig(54, 15, ByteOrder::kMotorola, false, 0.01, -67.67);
  EXPECT_NEAR(decode_signal(fr, f).value, 0x25B5 * 0.01 - 67.67, 1e-12);  // 28.86 km/h
  EXPECT_NEAR(decode_signal(rl, f).value, 0x258D * 0.01 - 67.67, 1e-12);
  EXPECT_NEAR(decode_signal(fr, f).value / 3.6, 8.016666666666667, 1e-12);  // truth CSV, first row
}

TEST(CodecIntel, SignedValueByHand) {
  const SignalDesc s = sig(16, 16, ByteOrder::kIntel, true, 0.1, 0, -800, 800);
  std::vector<std::uint8_t> f(4, 0);
  const auto r = encode_signal(s, -12.3, f);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.saturated);
  EXPECT_EQ(f, (std::vector<std::uint8_t>{0, 0, 0x85, 0xFF}));  // -123 = 0xFF85, low byte first
  EXPECT_NEAR(decode_signal(s, f).value, -12.3, 1e-12);
}

TEST(CodecIntel, SixtyFourBitSignedAndUnsigned) {
  const SignalDesc s = sig(0, 64, ByteOrder::kIntel, true);
  const SignalDesc u = sig(0, 64, ByteOrder::kIntel, false);
  const std::vector<std::uint8_t> ones(8, 0xFF);
  EXPECT_EQ(decode_signal(s, ones).value, -1.0);
  EXPECT_EQ(decode_signal(u, ones).value, 18446744073709551615.0);
  std::vector<std::uint8_t> f(8, 0);
  const auto r = encode_signal(s, -9223372036854775808.0, f);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(f, (std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0x80}));
  const auto big = encode_signal(u, 1e30, f);  // beyond 2^64: clamps to all ones
  EXPECT_TRUE(big.saturated);
  EXPECT_EQ(f, ones);
}

TEST(CodecFloat, Float32AndFloat64BitPatterns) {
  const SignalDesc f32 = sig(0, 32, ByteOrder::kIntel, false, 1, 0, 0, 0, ValueType::kFloat32);
  const SignalDesc f64 = sig(0, 64, ByteOrder::kIntel, false, 1, 0, 0, 0, ValueType::kFloat64);
  std::vector<std::uint8_t> f(8, 0);
  ASSERT_TRUE(encode_signal(f32, 1.5, f).ok());
  EXPECT_EQ(f, (std::vector<std::uint8_t>{0x00, 0x00, 0xC0, 0x3F, 0, 0, 0, 0}));  // 1.5f = 0x3FC00000
  ASSERT_TRUE(encode_signal(f64, -2.0, f).ok());
  EXPECT_EQ(f, (std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0xC0}));  // -2.0 = 0xC000000000000000
  EXPECT_EQ(decode_signal(f64, f).value, -2.0);
  // A NaN on the wire is reported, not passed on as a number.
  const std::vector<std::uint8_t> nan32{0x00, 0x00, 0xC0, 0x7F};
  EXPECT_EQ(decode_signal(f32, nan32).status, DecodeStatus::kNotFinite);
  // Float needs 32 bits: anything else is a bad layout, whatever the bytes.
  EXPECT_EQ(decode_signal(sig(0, 16, ByteOrder::kIntel, false, 1, 0, 0, 0, ValueType::kFloat32), f).status,
            DecodeStatus::kBadLayout);
}

TEST(CodecEncode, SaturatesToTheDbcRangeAndSaysSo) {
  const SignalDesc s = sig(16, 16, ByteOrder::kIntel, true, 0.1, 0, -800, 800);
  std::vector<std::uint8_t> f(4, 0);
  auto r = encode_signal(s, 900.0, f);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(r.raw, 8000U);
  EXPECT_NEAR(decode_signal(s, f).value, 800.0, 1e-9);
  r = encode_signal(s, -1e300, f);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(decode_signal(s, f).value, -800.0, 1e-9);
  r = encode_signal(s, 799.94, f);  // inside the range: rounds to 7999, not saturated
  EXPECT_FALSE(r.saturated);
  EXPECT_EQ(r.raw, 7999U);
}

TEST(CodecEncode, SaturatesToTheRawWidthWithoutADbcRange) {
  const SignalDesc s = sig(0, 8, ByteOrder::kIntel, true, 0.5, 10);  // [0|0]: no range
  std::vector<std::uint8_t> f(1, 0);
  auto r = encode_signal(s, 1000.0, f);
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(f[0], 0x7F);  // 127 * 0.5 + 10 = 73.5
  r = encode_signal(s, -1000.0, f);
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(f[0], 0x80);           // -128
  r = encode_signal(s, 10.26, f);  // (10.26 - 10) / 0.5 = 0.52 -> 1
  EXPECT_FALSE(r.saturated);
  EXPECT_EQ(f[0], 0x01);
}

TEST(CodecEncode, RoundsHalfAwayFromZero) {
  const SignalDesc s = sig(0, 8, ByteOrder::kIntel, true, 1.0, 0);
  std::vector<std::uint8_t> f(1, 0);
  EXPECT_EQ(encode_signal(s, 2.5, f).raw, 3U);
  EXPECT_EQ(encode_signal(s, -2.5, f).raw, static_cast<std::uint8_t>(-3));
  EXPECT_EQ(encode_signal(s, 2.49, f).raw, 2U);
}

TEST(CodecEncode, NegativeFactorRangeIsHonoured) {
  const SignalDesc s = sig(0, 8, ByteOrder::kIntel, false, -1.0, 0, -100, 0);
  std::vector<std::uint8_t> f(1, 0);
  auto r = encode_signal(s, -50, f);
  EXPECT_FALSE(r.saturated);
  EXPECT_EQ(f[0], 50);
  r = encode_signal(s, -200, f);
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(f[0], 100);
}

TEST(CodecEncode, NonFiniteValuesAndShortPayloadsWriteNothing) {
  const SignalDesc s = sig(0, 16, ByteOrder::kIntel, true, 0.1);
  std::vector<std::uint8_t> f{0xAA, 0xBB};
  EXPECT_EQ(encode_signal(s, std::numeric_limits<double>::quiet_NaN(), f).status, EncodeStatus::kNotFinite);
  EXPECT_EQ(encode_signal(s, std::numeric_limits<double>::infinity(), f).status, EncodeStatus::kNotFinite);
  EXPECT_EQ(f, (std::vector<std::uint8_t>{0xAA, 0xBB}));
  std::vector<std::uint8_t> one{0x11};
  EXPECT_EQ(encode_signal(s, 1.0, one).status, EncodeStatus::kTruncated);
  EXPECT_EQ(one[0], 0x11);
  EXPECT_EQ(encode_signal(sig(0, 8, ByteOrder::kIntel, false, 0.0), 1.0, f).status, EncodeStatus::kBadLayout);
}

TEST(CodecDecode, TruncatedPayloadAndRangeAreReported) {
  const SignalDesc s = sig(8, 16, ByteOrder::kIntel, false, 1, 0, 0, 1000);
  EXPECT_EQ(decode_signal(s, std::vector<std::uint8_t>{1, 2}).status, DecodeStatus::kTruncated);
  const auto r = decode_signal(s, std::vector<std::uint8_t>{0, 0xE9, 0x03});  // 1001
  EXPECT_EQ(r.status, DecodeStatus::kOutOfRange);
  EXPECT_EQ(r.value, 1001.0);
  EXPECT_EQ(decode_signal(s, std::vector<std::uint8_t>{0, 0xE8, 0x03}).status, DecodeStatus::kOk);  // 1000
}

TEST(CodecDecode, RangeEdgeIsNotRejectedByRoundingOfFactor) {
  // 32767 * 0.1 is 3276.7000000000003 in doubles; the DBC max 3276.7 must still accept it.
  const SignalDesc s = sig(0, 16, ByteOrder::kIntel, true, 0.1, 0, -3276.8, 3276.7);
  EXPECT_EQ(decode_signal(s, std::vector<std::uint8_t>{0xFF, 0x7F}).status, DecodeStatus::kOk);
  EXPECT_EQ(decode_signal(s, std::vector<std::uint8_t>{0x00, 0x80}).status, DecodeStatus::kOk);
}

// Found by fuzz_latctl_decoders: Mobileye C2 raw 12287 decodes to -0.0200000000005 (the DBC offset
// -0.031999023438 is -32767 * 9.765625e-7 rounded to 12 decimals), which decode accepts as the range minimum -0.02.
// Re-encoding it must give the same raw without claiming saturation.
TEST(CodecRoundTrip, ValueAcceptedAtTheRangeEdgeReencodesUnsaturated) {
  const SignalDesc c2 = sig(24, 16, ByteOrder::kIntel, false, 9.765625e-7, -0.031999023438, -0.02, 0.02);
  const std::vector<std::uint8_t> f{0, 0, 0, 0xFF, 0x2F, 0, 0, 0};  // raw 0x2FFF = 12287
  const DecodeResult d = decode_signal(c2, f);
  ASSERT_EQ(d.status, DecodeStatus::kOk);
  EXPECT_LT(d.value, -0.02);
  const EncodeResult e = physical_to_raw(c2, d.value);
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e.saturated);
  EXPECT_EQ(e.raw, 0x2FFFU);
}

TEST(CodecRoundTrip, EncodeThenDecodeReturnsTheValueWithinHalfAStep) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const auto len = static_cast<std::uint8_t>(2 + rng() % 31);
    const bool motorola = (rng() & 1U) != 0;
    const bool is_signed = (rng() & 1U) != 0;
    const auto start = static_cast<std::uint16_t>(motorola ? 7 + 8 * (rng() % 4) : rng() % 24);
    const double factor = std::ldexp(1.0 + u(rng) * 0.5, -static_cast<int>(rng() % 10));
    const double offset = u(rng) * 10;
    const SignalDesc s =
        sig(start, len, motorola ? ByteOrder::kMotorola : ByteOrder::kIntel, is_signed, factor, offset);
    const double lo = (is_signed ? -std::ldexp(1.0, len - 1) : 0.0) * factor + offset;
    const double hi = (is_signed ? std::ldexp(1.0, len - 1) - 1 : std::ldexp(1.0, len) - 1) * factor + offset;
    const double v = lo + (hi - lo) * (u(rng) + 1.0) / 2.0;
    std::vector<std::uint8_t> f(8, 0);
    const auto r = encode_signal(s, v, f);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r.saturated);
    EXPECT_NEAR(decode_signal(s, f).value, v, factor * 0.5 * (1 + 1e-9));
  }
}

// The engine is constexpr: a frame can be built and read back at compile time.
constexpr bool compile_time_round_trip() {
  std::array<std::uint8_t, 8> f{};
  const SignalDesc s{SignalLayout{12, 12, ByteOrder::kMotorola, true, ValueType::kInteger}, 0.5, -1.0, 0, 0};
  if (!encode_signal(s, -33.0, f).ok()) return false;
  return decode_signal(s, f).value == -33.0;
}
static_assert(compile_time_round_trip());

}  // namespace
}  // namespace latctl::dbc
