// Frames of latctl.dbc built by hand for the app tests, independently of the codec under test: bytes are put
// together with shifts from the layout in docs/can-interface.md / dbc/latctl.dbc (all Intel byte order), and the CRC is
// a bit-by-bit CRC-8/SAE-J1850 written here (not the table-driven one in dbc/e2e.hpp). Raw values are computed with the
// DBC factors and offsets by hand.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

#include "latctl/hal/can_frame.hpp"

namespace latctl::apptest {

// CRC-8/SAE-J1850, bitwise: poly 0x1D, init 0xFF, xor-out 0xFF.
inline std::uint8_t crc8_bitwise(std::initializer_list<std::uint8_t> head, const std::uint8_t* bytes, int n) {
  unsigned crc = 0xFF;
  auto feed = [&](std::uint8_t b) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = (crc & 0x80U) != 0 ? ((crc << 1U) ^ 0x1DU) & 0xFFU : (crc << 1U) & 0xFFU;
  };
  for (std::uint8_t b : head) feed(b);
  for (int i = 0; i < n; ++i) feed(bytes[i]);
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

// The latctl profile: CRC in byte 0 over id low, id high, bytes 1..len-1.
inline void seal(hal::CanFrame& f) {
  f.data[0] = crc8_bitwise({static_cast<std::uint8_t>(f.id & 0xFF), static_cast<std::uint8_t>(f.id >> 8)},
                           f.data.data() + 1, f.len - 1);
}

inline void put16(hal::CanFrame& f, int byte, std::uint16_t v) {
  f.data[static_cast<std::size_t>(byte)] = static_cast<std::uint8_t>(v & 0xFF);
  f.data[static_cast<std::size_t>(byte) + 1] = static_cast<std::uint8_t>(v >> 8);
}

inline std::uint16_t raw16(double physical, double factor, double offset = 0.0) {
  return static_cast<std::uint16_t>(static_cast<std::int32_t>(std::lround((physical - offset) / factor)) & 0xFFFF);
}

inline hal::CanFrame base(std::uint32_t id, std::uint8_t len, std::int64_t t_ns) {
  hal::CanFrame f;
  f.id = id;
  f.len = len;
  f.timestamp_ns = t_ns;
  return f;
}

// 0x100: CHECKSUM 0|8, COUNTER 8|4, VEHICLE_SPEED 16|16 signed x0.01 m/s, YAW_RATE 32|16 signed x0.0001 rad/s.
inline hal::CanFrame vehicle_dynamics(std::uint8_t counter, double speed_mps, double yaw_rate_rad_s,
                                      std::int64_t t_ns = 0) {
  hal::CanFrame f = base(0x100, 8, t_ns);
  f.data[1] = counter & 0x0F;
  put16(f, 2, raw16(speed_mps, 0.01));
  put16(f, 4, raw16(yaw_rate_rad_s, 0.0001));
  seal(f);
  return f;
}

// 0x110: COUNTER 8|4, EPS_STATE 12|4 (0 not ready, 1 ready, 2 fault, 3 active), STEER_ANGLE 16|16 x0.1 deg,
// STEER_RATE 32|16 x0.1 deg/s, DRIVER_TORQUE 48|12 signed x0.01 Nm.
inline hal::CanFrame eps_status(std::uint8_t counter, std::uint8_t state, double angle_deg, double rate_deg_s,
                                double torque_nm, std::int64_t t_ns = 0) {
  hal::CanFrame f = base(0x110, 8, t_ns);
  f.data[1] = static_cast<std::uint8_t>((counter & 0x0F) | ((state & 0x0F) << 4));
  put16(f, 2, raw16(angle_deg, 0.1));
  put16(f, 4, raw16(rate_deg_s, 0.1));
  const auto torque = static_cast<std::uint16_t>(raw16(torque_nm, 0.01) & 0x0FFF);
  f.data[6] = static_cast<std::uint8_t>(torque & 0xFF);
  f.data[7] = static_cast<std::uint8_t>(torque >> 8);
  seal(f);
  return f;
}

// 0x120 (2 bytes): COUNTER 8|4, LKA_SWITCH 12|1.
inline hal::CanFrame lka_request(std::uint8_t counter, bool on, std::int64_t t_ns = 0) {
  hal::CanFrame f = base(0x120, 2, t_ns);
  f.data[1] = static_cast<std::uint8_t>((counter & 0x0F) | (on ? 0x10 : 0x00));
  seal(f);
  return f;
}

// Lane A (0x766 left, 0x768 right), Mobileye sign (y positive RIGHT): LANE_TYPE 0|4, QUALITY 4|2,
// MODEL_DEGREE 6|2, C0 8|16 signed /256 m, C2 24|16 x9.765625e-7 offset -0.031999023438, C3 40|16
// x3.7252903e-9 offset -0.00012206658721, MARKING_WIDTH 56|8 x0.01 m.
inline hal::CanFrame lane_a(std::uint32_t id, std::uint8_t quality, double c0_m, double c2, double c3,
                            std::int64_t t_ns = 0) {
  hal::CanFrame f = base(id, 8, t_ns);
  f.data[0] = static_cast<std::uint8_t>(1 | ((quality & 3) << 4) | (3 << 6));  // solid, cubic
  put16(f, 1, raw16(c0_m, 1.0 / 256.0));
  put16(f, 3, raw16(c2, 9.765625e-7, -0.031999023438));
  put16(f, 5, raw16(c3, 3.7252903e-9, -0.00012206658721));
  f.data[7] = 15;  // 0.15 m marking
  return f;
}

// Lane B (0x767 left, 0x769 right): C1 0|16 /1024 offset -31.9990234375 rad, VIEW_RANGE 16|15 /256 m,
// VIEW_RANGE_AVAILABILITY 31|1.
inline hal::CanFrame lane_b(std::uint32_t id, double c1_rad, double view_range_m, bool available,
                            std::int64_t t_ns = 0) {
  hal::CanFrame f = base(id, 8, t_ns);
  put16(f, 0, raw16(c1_rad, 1.0 / 1024.0, -31.9990234375));
  const auto vr = static_cast<std::uint16_t>(raw16(view_range_m, 1.0 / 256.0) & 0x7FFF);
  put16(f, 2, static_cast<std::uint16_t>(vr | (available ? 0x8000 : 0)));
  return f;
}

// STEERING_COMMAND 0x200 (4 bytes) read back by hand: COUNTER 8|4, STEER_REQUEST 12|1, STEER_ANGLE_CMD 16|16
// signed x0.1 deg.
struct Command {
  bool crc_ok = false;
  std::uint8_t counter = 0;
  bool request = false;
  double angle_deg = 0.0;
};
inline Command read_command(const hal::CanFrame& f) {
  Command c;
  c.crc_ok = f.len == 4 &&
             f.data[0] == crc8_bitwise({static_cast<std::uint8_t>(f.id & 0xFF), static_cast<std::uint8_t>(f.id >> 8)},
                                       f.data.data() + 1, 3);
  c.counter = f.data[1] & 0x0F;
  c.request = (f.data[1] & 0x10) != 0;
  c.angle_deg = static_cast<std::int16_t>(static_cast<std::uint16_t>(f.data[2] | (f.data[3] << 8))) * 0.1;
  return c;
}

// LATCTL_STATUS 0x210: MODE 0|4, LOOP_OVERRUNS 4|8, FAULT_BITS 12|16, LATERAL_ERROR 28|12 signed x0.001 m,
// HEADING_ERROR 40|12 signed x0.001 rad, WAKEUP_LATENCY_MAX 52|12 x10 us.
struct Status {
  unsigned mode = 0, overruns = 0, fault_bits = 0;
  double lateral_error_m = 0.0, heading_error_rad = 0.0, wakeup_latency_us = 0.0;
};
inline Status read_status(const hal::CanFrame& f) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | f.data[static_cast<std::size_t>(i)];
  const auto sext12 = [](std::uint64_t x) { return x & 0x800 ? static_cast<int>(x) - 4096 : static_cast<int>(x); };
  Status s;
  s.mode = static_cast<unsigned>(v & 0xF);
  s.overruns = static_cast<unsigned>((v >> 4) & 0xFF);
  s.fault_bits = static_cast<unsigned>((v >> 12) & 0xFFFF);
  s.lateral_error_m = sext12((v >> 28) & 0xFFF) * 0.001;
  s.heading_error_rad = sext12((v >> 40) & 0xFFF) * 0.001;
  s.wakeup_latency_us = static_cast<double>((v >> 52) & 0xFFF) * 10.0;
  return s;
}

}  // namespace latctl::apptest
