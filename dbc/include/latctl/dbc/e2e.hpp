// End-to-end protection, in one place: latctl's CRC-8/SAE-J1850 with its 4-bit counter, and the checksum kinds of
// the vehicle ports (Toyota's byte sum, with an optional counter). Encoders call fill_e2e() after packing the
// signals; the RX layer calls verify_e2e() and counter_modulus().
// latctl CRC input: the two bytes of the CAN ID (little-endian: id & 0xFF, then (id >> 8) & 0xFF, the "data ID"),
// then every payload byte except the checksum byte, in payload order.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/signal_desc.hpp"

namespace latctl::dbc {

// CRC-8/SAE-J1850: poly 0x1D, init 0xFF, no reflection, xor-out 0xFF. Check value of "123456789" is 0x4B.
inline constexpr std::uint8_t kCrc8J1850Poly = 0x1D;
inline constexpr std::uint8_t kCrc8J1850Init = 0xFF;
inline constexpr std::uint8_t kCrc8J1850XorOut = 0xFF;

namespace detail {
[[nodiscard]] constexpr std::array<std::uint8_t, 256> make_crc8_table(std::uint8_t poly) noexcept {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    auto c = static_cast<std::uint8_t>(i);
    for (int b = 0; b < 8; ++b) {
      c = static_cast<std::uint8_t>((c & 0x80U) != 0 ? (c << 1U) ^ poly : (c << 1U));
    }
    t[i] = c;
  }
  return t;
}
inline constexpr auto kCrc8J1850Table = make_crc8_table(kCrc8J1850Poly);

[[nodiscard]] constexpr std::uint8_t crc8_update(std::uint8_t crc, std::uint8_t byte) noexcept {
  return kCrc8J1850Table[static_cast<std::uint8_t>(crc ^ byte)];
}
}  // namespace detail

// Plain CRC-8/SAE-J1850 of a byte string (init and xor-out applied).
[[nodiscard]] constexpr std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept {
  std::uint8_t crc = kCrc8J1850Init;
  for (const std::uint8_t b : bytes) crc = detail::crc8_update(crc, b);
  return static_cast<std::uint8_t>(crc ^ kCrc8J1850XorOut);
}

// The checksum the latctl profile puts into payload[checksum_byte].
[[nodiscard]] constexpr std::uint8_t latctl_checksum(std::uint32_t id, std::span<const std::uint8_t> payload,
                                                     std::size_t checksum_byte) noexcept {
  std::uint8_t crc = kCrc8J1850Init;
  crc = detail::crc8_update(crc, static_cast<std::uint8_t>(id & 0xFFU));
  crc = detail::crc8_update(crc, static_cast<std::uint8_t>((id >> 8U) & 0xFFU));
  for (std::size_t i = 0; i < payload.size(); ++i) {
    if (i != checksum_byte) crc = detail::crc8_update(crc, payload[i]);
  }
  return static_cast<std::uint8_t>(crc ^ kCrc8J1850XorOut);
}

inline constexpr std::uint8_t kCounterModulus = 16;

[[nodiscard]] constexpr std::uint8_t next_counter(std::uint8_t counter) noexcept {
  return static_cast<std::uint8_t>((counter + 1U) % kCounterModulus);
}

// True when `current` is the frame right after `previous` (+1 mod 16). A repeated or jumping counter is not.
[[nodiscard]] constexpr bool counter_follows(std::uint8_t previous, std::uint8_t current) noexcept {
  return current == next_counter(previous);
}

// Toyota's checksum (as opendbc documents it): (id >> 8) + (id & 0xFF) + length + every payload byte except the
// checksum byte, modulo 256.
[[nodiscard]] constexpr std::uint8_t toyota_checksum(std::uint32_t id, std::span<const std::uint8_t> payload,
                                                     std::size_t checksum_byte) noexcept {
  unsigned sum = ((id >> 8U) & 0xFFU) + (id & 0xFFU) + static_cast<unsigned>(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) {
    if (i != checksum_byte) sum += payload[i];
  }
  return static_cast<std::uint8_t>(sum & 0xFFU);
}

[[nodiscard]] constexpr bool has_counter(const E2EDesc& e) noexcept {
  return e.profile == E2EProfile::kCrc8J1850Counter4 || (e.profile == E2EProfile::kToyotaSum && e.counter.length > 0);
}

// The counter's modulus: 16 for the latctl profile, 2^bits for a port's counter (1 when there is none).
[[nodiscard]] constexpr unsigned counter_modulus(const E2EDesc& e) noexcept {
  if (e.profile == E2EProfile::kCrc8J1850Counter4) return kCounterModulus;
  return has_counter(e) && e.counter.length <= 8 ? 1U << e.counter.length : 1U;
}

// A descriptor the profile can work with: checksum byte inside the message (Toyota: the last byte), the counter
// unsigned (latctl: 4 bits; Toyota: none or 1..8 bits), inside the message and not overlapping the checksum byte.
[[nodiscard]] constexpr bool e2e_is_valid(const E2EDesc& e, std::size_t message_length) noexcept {
  if (e.profile == E2EProfile::kNone) return true;
  if (e.checksum_byte >= message_length) return false;
  if (e.profile == E2EProfile::kToyotaSum && e.checksum_byte + 1U != message_length) return false;
  if (!has_counter(e)) return true;
  const SignalLayout& c = e.counter;
  const bool width_ok = e.profile == E2EProfile::kCrc8J1850Counter4 ? c.length == 4 : c.length <= 8;
  if (!width_ok || c.is_signed || c.value_type != ValueType::kInteger) return false;
  const std::size_t need = bytes_needed(c);
  if (need == 0 || need > message_length) return false;
  std::array<std::uint8_t, kMaxPayloadBytes> probe{};
  insert_bits(c, (1U << c.length) - 1U, probe);
  return probe[e.checksum_byte] == 0;
}

[[nodiscard]] constexpr std::uint8_t checksum_of(const E2EDesc& e, std::uint32_t id,
                                                 std::span<const std::uint8_t> payload) noexcept {
  return e.profile == E2EProfile::kToyotaSum ? toyota_checksum(id, payload, e.checksum_byte)
                                             : latctl_checksum(id, payload, e.checksum_byte);
}

// Writes the counter (mod counter_modulus) and then the checksum. Returns false (payload untouched) when the descriptor
// is not usable for this payload. Messages without a profile are left as they are and return true.
constexpr bool fill_e2e(const E2EDesc& e, std::uint32_t id, std::uint8_t counter,
                        std::span<std::uint8_t> payload) noexcept {
  if (e.profile == E2EProfile::kNone) return true;
  if (!e2e_is_valid(e, payload.size())) return false;
  if (has_counter(e)) insert_bits(e.counter, counter % counter_modulus(e), payload);
  payload[e.checksum_byte] = checksum_of(e, id, payload);
  return true;
}

struct E2ECheck {
  bool usable = false;       // descriptor valid for this payload length
  bool checksum_ok = false;  // CRC matches
  std::uint8_t counter = 0;  // the frame's counter (valid when usable and has_counter)
};

[[nodiscard]] constexpr E2ECheck verify_e2e(const E2EDesc& e, std::uint32_t id,
                                            std::span<const std::uint8_t> payload) noexcept {
  if (e.profile == E2EProfile::kNone) return {true, true, 0};
  if (!e2e_is_valid(e, payload.size())) return {};
  E2ECheck r;
  r.usable = true;
  r.checksum_ok = payload[e.checksum_byte] == checksum_of(e, id, payload);
  r.counter = has_counter(e) ? static_cast<std::uint8_t>(extract_bits(e.counter, payload)) : 0;
  return r;
}

}  // namespace latctl::dbc
