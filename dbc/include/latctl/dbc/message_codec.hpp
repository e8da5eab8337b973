// Whole-message encode/decode steps that the generated typed wrappers (latctl_messages.hpp, made at build time
// from dbc/latctl.dbc by `latctl dbc codegen`) are written in: zero the payload, pack each field with
// saturation, then counter and checksum (e2e.hpp, the only place that computes them); or check the length and
// unpack each field, collecting per-signal range and finiteness flags. constexpr, noexcept, no heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/signal_desc.hpp"

namespace latctl::dbc {

// Bit i of a mask is signal i of the message (generated wrappers name them: Message::bit(Message::kSignal)).
struct EncodeReport {
  EncodeStatus status = EncodeStatus::kOk;  // first failure; the payload must not be sent unless kOk
  std::uint32_t saturated_mask = 0;         // signals clamped to their DBC range or raw width
  std::uint32_t failed_mask = 0;            // signals not written (non-finite value)
  [[nodiscard]] constexpr bool ok() const noexcept { return status == EncodeStatus::kOk; }
  [[nodiscard]] constexpr bool saturated() const noexcept { return saturated_mask != 0; }
};

struct DecodeReport {
  bool length_ok = false;               // payload length equals the message length
  std::uint32_t out_of_range_mask = 0;  // decoded value outside the DBC [min|max]
  std::uint32_t not_finite_mask = 0;    // NaN / inf
  [[nodiscard]] constexpr bool ok() const noexcept {
    return length_ok && out_of_range_mask == 0 && not_finite_mask == 0;
  }
};

inline constexpr std::size_t kMaxReportedSignals = 32;

// Zeroes the message's bytes (unused bits go out as 0). Fails when the buffer cannot hold the message.
[[nodiscard]] constexpr EncodeReport begin_encode(const MessageDesc& d, std::span<std::uint8_t> payload) noexcept {
  EncodeReport r;
  if (payload.size() < d.length) {
    r.status = EncodeStatus::kTruncated;
    return r;
  }
  for (std::size_t i = 0; i < d.length; ++i) payload[i] = 0;
  return r;
}

LATCTL_CODEC_INLINE constexpr void encode_field(const MessageDesc& d, std::size_t index, double value,
                                                std::span<std::uint8_t> payload, EncodeReport& r) noexcept {
  const auto bit = index < kMaxReportedSignals ? (std::uint32_t{1} << index) : 0U;
  if (index >= d.signals.size()) {
    if (r.ok()) r.status = EncodeStatus::kBadLayout;
    return;
  }
  const EncodeResult e = encode_signal(d.signals[index], value, payload.first(d.length));
  if (!e.ok()) {
    r.failed_mask |= bit;
    if (r.ok()) r.status = e.status;
    return;
  }
  if (e.saturated) r.saturated_mask |= bit;
}

// Counter and checksum last, over the final payload. No-op for messages without an E2E profile.
constexpr void finish_encode(const MessageDesc& d, std::uint8_t counter, std::span<std::uint8_t> payload,
                             EncodeReport& r) noexcept {
  if (!r.ok()) return;
  if (!fill_e2e(d.e2e, d.id, counter, payload.first(d.length))) r.status = EncodeStatus::kBadLayout;
}

[[nodiscard]] constexpr DecodeReport begin_decode(const MessageDesc& d,
                                                  std::span<const std::uint8_t> payload) noexcept {
  DecodeReport r;
  r.length_ok = payload.size() == d.length;
  return r;
}

// The decoded physical value (0 when it could not be decoded), with the signal's flags added to r.
[[nodiscard]] constexpr double decode_field(const MessageDesc& d, std::size_t index,
                                            std::span<const std::uint8_t> payload, DecodeReport& r) noexcept {
  const auto bit = index < kMaxReportedSignals ? (std::uint32_t{1} << index) : 0U;
  if (index >= d.signals.size()) {
    r.length_ok = false;
    return 0.0;
  }
  const DecodeResult v = decode_signal(d.signals[index], payload);
  switch (v.status) {
    case DecodeStatus::kOk: return v.value;
    case DecodeStatus::kOutOfRange: r.out_of_range_mask |= bit; return v.value;
    case DecodeStatus::kNotFinite: r.not_finite_mask |= bit; return v.value;
    case DecodeStatus::kTruncated:
    case DecodeStatus::kBadLayout: r.length_ok = false; return 0.0;
  }
  return 0.0;
}

}  // namespace latctl::dbc
