// Signal and message descriptors: the plain, constexpr-friendly data that drives the one pack/unpack engine
// (codec.hpp). The generated latctl.dbc tables are arrays of these; the run-time DBC model (database.hpp) holds
// one per parsed signal. No heap, no exceptions: usable inside the 100 Hz cycle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace latctl::dbc {

// DBC `@1` is Intel (little endian), `@0` is Motorola (big endian).
enum class ByteOrder : std::uint8_t { kIntel, kMotorola };

// SIG_VALTYPE_ 1 = IEEE float (32-bit signal), 2 = IEEE double (64-bit signal); otherwise an integer.
enum class ValueType : std::uint8_t { kInteger, kFloat32, kFloat64 };

inline constexpr std::size_t kMaxPayloadBytes = 64;  // CAN FD
inline constexpr std::size_t kMaxSignalBits = 64;

// Where the raw bits of a signal sit in the payload. start_bit is the DBC start bit: for Intel the least
// significant bit, for Motorola the most significant bit, both in the DBC "sawtooth" numbering
// (bit b is bit b % 8 of byte b / 8).
struct SignalLayout {
  std::uint16_t start_bit = 0;
  std::uint8_t length = 0;  // 1..64
  ByteOrder order = ByteOrder::kIntel;
  bool is_signed = false;
  ValueType value_type = ValueType::kInteger;
};

// A signal as the engine sees it: layout plus linear scaling physical = raw * factor + offset and the DBC
// range. DBC writes [0|0] (or any min >= max) for "no range": then only the raw width limits a value.
struct SignalDesc {
  SignalLayout layout{};
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;

  [[nodiscard]] constexpr bool has_range() const noexcept { return minimum < maximum; }
};

// End-to-end protection applied to a message. Declared in the DBC with the message attribute
// `LatctlE2EProfile` (see dbc/latctl.dbc); foreign DBCs have none.
enum class E2EProfile : std::uint8_t {
  kNone,
  // CRC-8/SAE-J1850 in a whole payload byte over [id low byte, id high byte, every other payload byte], plus
  // a 4-bit counter that steps +1 mod 16 per frame.
  kCrc8J1850Counter4,
  // Toyota's checksum: the low byte of the sum of the id's high and low bytes, the payload length and every payload
  // byte but the checksum, which is the last byte. An optional counter of 1..8 bits steps +1 mod 2^bits per frame
  // (counter.length == 0: none). Declared by a vehicle port, never by a DBC attribute.
  kToyotaSum,
};

struct E2EDesc {
  E2EProfile profile = E2EProfile::kNone;
  std::uint8_t checksum_byte = 0;  // payload byte that carries the CRC
  SignalLayout counter{};          // unsigned; 4 bits for kCrc8J1850Counter4, 0 (none) to 8 for kToyotaSum
};

// One message: its identifier, payload length, nominal period and signals. `signals` views static storage in
// generated code, or a vector owned by the run-time model.
struct MessageDesc {
  std::uint32_t id = 0;  // 11- or 29-bit, no flag bits
  bool extended = false;
  std::uint8_t length = 0;          // payload bytes
  std::uint32_t cycle_time_ms = 0;  // 0: not periodic / not declared
  std::span<const SignalDesc> signals{};
  E2EDesc e2e{};
};

}  // namespace latctl::dbc
