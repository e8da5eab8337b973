// The vehicle side of the simulated bus: sensor messages -> frames, checked byte by byte against frames worked out
// by hand from dbc/latctl.dbc (bit positions, factors, offsets, the Mobileye sign), with the CRC computed bitwise
// here; and the EPS's reading of STEERING_COMMAND (accept, reject on CRC/length, count counter jumps).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "latctl/plant/messages.hpp"
#include "latctl/sim/vehicle_frames.hpp"

namespace latctl::sim {
namespace {

// CRC-8/SAE-J1850, bit by bit (poly 0x1D, init 0xFF, xor-out 0xFF) over the id's two bytes little-endian and the
// payload without its checksum byte 0.
std::uint8_t crc_bitwise(std::uint32_t id, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> bytes{static_cast<std::uint8_t>(id & 0xFF), static_cast<std::uint8_t>(id >> 8)};
  bytes.insert(bytes.end(), payload.begin() + 1, payload.end());
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = static_cast<std::uint8_t>((crc & 0x80) ? (crc << 1) ^ 0x1D : crc << 1);
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

std::vector<std::uint8_t> bytes_of(const hal::CanFrame& f) { return {f.data.begin(), f.data.begin() + f.len}; }

TEST(VehicleFrames, CrcReferenceHasTheStandardCheckValue) {
  // Sanity of the test's own CRC: CRC-8/SAE-J1850 of "123456789" is 0x4B.
  std::uint8_t crc = 0xFF;
  for (char c : std::string("123456789")) {
    crc ^= static_cast<std::uint8_t>(c);
    for (int i = 0; i < 8; ++i) crc = static_cast<std::uint8_t>((crc & 0x80) ? (crc << 1) ^ 0x1D : crc << 1);
  }
  EXPECT_EQ(crc ^ 0xFF, 0x4B);
}

TEST(VehicleFrames, MotionSampleBecomesVehicleDynamicsByHand) {
  VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> out;
  plant::MotionSample m;
  m.time_s = 1.5;
  m.publish_time_s = 1.5;
  m.speed_mps = 20.02;         // 0.01 m/s -> raw 2002 = 0x07D2
  m.yaw_rate_rad_s = -0.0123;  // 0.0001 rad/s -> raw -123 = 0xFF85
  enc.encode(m, out);
  enc.encode(m, out);
  ASSERT_EQ(out.size(), 2u);
  const hal::CanFrame& f = out[0];
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.timestamp_ns, 1'500'000'000);
  std::vector<std::uint8_t> want{0x00, 0x00, 0xD2, 0x07, 0x85, 0xFF, 0x00, 0x00};  // counter 0 in byte 1
  want[0] = crc_bitwise(0x100, want);
  EXPECT_EQ(bytes_of(f), want);
  std::vector<std::uint8_t> want2 = want;
  want2[1] = 0x01;  // counter +1
  want2[0] = crc_bitwise(0x100, want2);
  EXPECT_EQ(bytes_of(out[1]), want2);
  EXPECT_TRUE(enc.sent().have_speed);
  EXPECT_NEAR(enc.sent().speed_mps, 20.02, 1e-9);
  EXPECT_EQ(enc.stats().frames, 2u);
}

TEST(VehicleFrames, EpsSampleCarriesStateAngleRateTorque) {
  VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> out;
  plant::EpsSample e;
  e.publish_time_s = 0.25;
  e.swa_rad = 12.3 * 3.14159265358979323846 / 180.0;         // 0.1 deg -> raw 123 = 0x007B
  e.swa_rate_rad_s = -1.0 * 3.14159265358979323846 / 180.0;  // -1 deg/s -> raw -10 = 0xFFF6
  e.driver_torque_nm = 1.5;                                  // 0.01 N m, 12 bits at 48 -> raw 150 = 0x096
  e.state = plant::EpsState::kFault;                         // EPS_STATE FAULT = 2 (VAL_ 272) at bits 12..15
  enc.encode(e, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x110u);
  std::vector<std::uint8_t> want{0x00, 0x20, 0x7B, 0x00, 0xF6, 0xFF, 0x96, 0x00};
  want[0] = crc_bitwise(0x110, want);
  EXPECT_EQ(bytes_of(out[0]), want);
  EXPECT_NEAR(enc.sent().swa_deg, 12.3, 1e-9);

  e.state = plant::EpsState::kReady;  // READY = 1
  out.clear();
  enc.encode(e, out);
  EXPECT_EQ(out[0].data[1], 0x11);  // counter 1, state 1
}

TEST(VehicleFrames, LkaSwitchFrame) {
  VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> out;
  enc.encode(plant::LkaSwitchSample{0.05, 0.05, true}, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x120u);
  EXPECT_EQ(out[0].len, 2);
  std::vector<std::uint8_t> want{0x00, 0x10};  // counter 0, switch bit 12
  want[0] = crc_bitwise(0x120, want);
  EXPECT_EQ(bytes_of(out[0]), want);
}

TEST(VehicleFrames, CameraFrameIsFourMobileyeFramesWithTheSignMirrored) {
  VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> out;
  plant::CameraFrame c;
  c.exposure_time_s = 2.0;
  c.publish_time_s = 2.06;
  // ISO 8855 (y left). Values exactly representable in the Mobileye scaling.
  c.left = {1.75, 0.0625, 0.0005, 0.0, 3, 60.0};
  c.right = {-1.75, 0.0625, 0.0005, 0.0, 0, 0.0};  // not seen
  enc.encode(c, out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].id, 0x766u);
  EXPECT_EQ(out[1].id, 0x767u);
  EXPECT_EQ(out[2].id, 0x768u);
  EXPECT_EQ(out[3].id, 0x769u);
  for (const auto& f : out) EXPECT_EQ(f.timestamp_ns, 2'060'000'000);  // publish time: the frames carry no stamp

  // Left A. byte 0: type SOLID (1) | quality 3 << 4 | degree CUBIC (3) << 6 = 0xF1. C0 Mobileye = -1.75 m
  // -> -448 = 0xFE40. C2 Mobileye = -0.0005 -> (-0.0005 + 0.031999023438) / 9.765625e-7 = 32255 = 0x7DFF.
  // C3 = 0 -> 0.00012206658721 / 3.7252903e-9 = 32767 = 0x7FFF. Marking width 0.15 m -> 15.
  EXPECT_EQ(bytes_of(out[0]), (std::vector<std::uint8_t>{0xF1, 0x40, 0xFE, 0xFF, 0x7D, 0xFF, 0x7F, 0x0F}));
  // Left B. C1 Mobileye = -0.0625 -> (-0.0625 + 31.9990234375) * 1024 = 32703 = 0x7FBF. View range 60 m -> 15360 =
  // 0x3C00 at bits 16..30, availability bit 31 set.
  EXPECT_EQ(bytes_of(out[1]), (std::vector<std::uint8_t>{0xBF, 0x7F, 0x00, 0xBC, 0, 0, 0, 0}));
  // Right line not seen: quality 0, type INVALID (6), degree NONE; its coefficients still go out (mirrored), as a
  // camera sends its last model with quality 0; availability 0, width 0.
  EXPECT_EQ(out[2].data[0], 0x06);
  EXPECT_EQ(out[2].data[1], 0xC0);  // C0 Mobileye = +1.75 -> 448 = 0x01C0
  EXPECT_EQ(out[2].data[2], 0x01);
  EXPECT_EQ(out[2].data[7], 0x00);
  EXPECT_EQ(out[3].data[3] & 0x80, 0x00);
}

TEST(VehicleFrames, OutOfRangeLaneValueIsClampedAndCounted) {
  VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> out;
  plant::CameraFrame c;
  c.left = {1.8, 0.0, 0.0, 5e-4, 3, 60.0};  // |C3| beyond the Mobileye range of 1.2e-4
  c.right = {-1.8, 0.0, 0.0, 0.0, 3, 60.0};
  enc.encode(c, out);
  EXPECT_EQ(out.size(), 4u);
  EXPECT_EQ(enc.stats().saturated_frames, 1u);
}

hal::CanFrame command_frame(double angle_deg_times10_raw, bool request, std::uint8_t counter) {
  hal::CanFrame f;
  f.id = 0x200;
  f.len = 4;
  const auto raw = static_cast<std::uint16_t>(static_cast<std::int16_t>(angle_deg_times10_raw));
  std::vector<std::uint8_t> p{0x00, static_cast<std::uint8_t>((counter & 0x0F) | (request ? 0x10 : 0x00)),
                              static_cast<std::uint8_t>(raw & 0xFF), static_cast<std::uint8_t>(raw >> 8)};
  p[0] = crc_bitwise(0x200, p);
  for (std::size_t i = 0; i < p.size(); ++i) f.data[i] = p[i];
  return f;
}

TEST(EcuFrameDecoder, AcceptsAHandBuiltCommand) {
  EcuFrameDecoder d;
  hal::CanFrame f = command_frame(-123, true, 0);
  f.timestamp_ns = 42;
  EXPECT_EQ(d.decode(f), EcuFrameDecoder::Kind::kCommand);
  EXPECT_TRUE(d.command().valid);
  EXPECT_TRUE(d.command().request);
  EXPECT_NEAR(d.command().swa_cmd_deg, -12.3, 1e-9);
  EXPECT_EQ(d.command().time_ns, 42);
}

TEST(EcuFrameDecoder, RejectsBadChecksumAndLengthKeepingTheLastGoodCommand) {
  EcuFrameDecoder d;
  ASSERT_EQ(d.decode(command_frame(50, true, 0)), EcuFrameDecoder::Kind::kCommand);
  hal::CanFrame bad = command_frame(-50, true, 1);
  bad.data[2] ^= 0x01;  // one bit flipped after the CRC was computed
  EXPECT_EQ(d.decode(bad), EcuFrameDecoder::Kind::kRejected);
  EXPECT_EQ(d.stats().bad_checksum, 1u);
  EXPECT_NEAR(d.command().swa_cmd_deg, 5.0, 1e-9);
  hal::CanFrame shortf = command_frame(-50, true, 1);
  shortf.len = 3;
  EXPECT_EQ(d.decode(shortf), EcuFrameDecoder::Kind::kRejected);
  EXPECT_EQ(d.stats().bad_length, 1u);
  EXPECT_NEAR(d.command().swa_cmd_deg, 5.0, 1e-9);
}

TEST(EcuFrameDecoder, CountsACounterJumpButUsesTheFrame) {
  EcuFrameDecoder d;
  ASSERT_EQ(d.decode(command_frame(10, true, 0)), EcuFrameDecoder::Kind::kCommand);
  ASSERT_EQ(d.decode(command_frame(20, true, 1)), EcuFrameDecoder::Kind::kCommand);
  EXPECT_EQ(d.stats().counter_errors, 0u);
  ASSERT_EQ(d.decode(command_frame(30, false, 3)), EcuFrameDecoder::Kind::kCommand);  // 2 lost
  EXPECT_EQ(d.stats().counter_errors, 1u);
  EXPECT_FALSE(d.command().request);
  EXPECT_NEAR(d.command().swa_cmd_deg, 3.0, 1e-9);
  ASSERT_EQ(d.decode(command_frame(30, false, 3)), EcuFrameDecoder::Kind::kCommand);  // repeated
  EXPECT_EQ(d.stats().counter_errors, 2u);
}

TEST(EcuFrameDecoder, ReadsTheStatusModeAndIgnoresForeignFrames) {
  EcuFrameDecoder d;
  hal::CanFrame s;
  s.id = 0x210;
  s.len = 8;
  s.data[0] = 0x03;  // MODE = RAMP_OUT (bits 0..3)
  EXPECT_EQ(d.decode(s), EcuFrameDecoder::Kind::kStatus);
  EXPECT_EQ(d.status().mode, core::Mode::kRampOut);
  hal::CanFrame other;
  other.id = 0x100;
  other.len = 8;
  EXPECT_EQ(d.decode(other), EcuFrameDecoder::Kind::kIgnored);
  EXPECT_EQ(d.stats().ignored, 1u);
}

}  // namespace
}  // namespace latctl::sim
