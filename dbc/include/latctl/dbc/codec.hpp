// The one pack/unpack engine: raw bits <-> payload for Intel and Motorola layouts, raw <-> physical with
// sign, factor, offset, float/double value types, range checks on decode and saturation on encode.
// Everything is constexpr, noexcept and allocation-free, so the generated latctl.dbc wrappers and the 100 Hz
// cycle use exactly the code the run-time DBC decoder and the tests use.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "latctl/dbc/signal_desc.hpp"

// The generated wrappers call the encode chain with compile-time descriptors (constexpr MessageDesc, constant
// signal index). Forced inlining lets the compiler fold every layout / range check and the raw bounds into
// constants, which halved the TX encoding cost of a cycle; a real call per signal kept all of them at run time.
#if defined(__GNUC__) || defined(__clang__)
#define LATCTL_CODEC_INLINE [[gnu::always_inline]] inline
#else
#define LATCTL_CODEC_INLINE inline
#endif

namespace latctl::dbc {

namespace detail {

[[nodiscard]] constexpr std::uint64_t low_mask(unsigned bits) noexcept {
  return bits >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1U);
}

// std::isfinite is not constexpr in C++20; inf - inf and NaN - NaN are NaN, which compares unequal to 0.
[[nodiscard]] constexpr bool is_finite(double x) noexcept { return x == x && (x - x) == 0.0; }

[[nodiscard]] constexpr double abs(double x) noexcept { return x < 0.0 ? -x : x; }

inline constexpr double kTwoPow63 = 9223372036854775808.0;
inline constexpr double kTwoPow64 = 18446744073709551616.0;

// floor/ceil/round without <cmath> (not constexpr before C++23). Doubles of magnitude >= 2^52 are integers.
[[nodiscard]] LATCTL_CODEC_INLINE constexpr double floor_small(double x) noexcept {
  if (abs(x) >= 4503599627370496.0 || x != x) return x;
  const auto t = static_cast<double>(static_cast<std::int64_t>(x));
  return x < t ? t - 1.0 : t;
}
[[nodiscard]] constexpr double ceil_small(double x) noexcept { return -floor_small(-x); }
[[nodiscard]] LATCTL_CODEC_INLINE constexpr double round_half_away(double x) noexcept {
  if (abs(x) >= 4503599627370496.0 || x != x) return x;
  return x >= 0.0 ? floor_small(x + 0.5) : -floor_small(-x + 0.5);
}
[[nodiscard]] constexpr double clamp(double x, double lo, double hi) noexcept {
  return x < lo ? lo : (x > hi ? hi : x);
}

}  // namespace detail

// Number of payload bytes a layout reaches (1 + index of its last byte); 0 if no payload could hold it.
[[nodiscard]] LATCTL_CODEC_INLINE constexpr std::size_t bytes_needed(const SignalLayout& l) noexcept {
  if (l.length == 0 || l.length > kMaxSignalBits || l.start_bit >= 8 * kMaxPayloadBytes) return 0;
  std::size_t bytes = 0;
  if (l.order == ByteOrder::kIntel) {
    bytes = (static_cast<std::size_t>(l.start_bit) + l.length - 1U) / 8U + 1U;
  } else {
    // Motorola: the MSB sits at bit (start % 8) of byte start / 8; lower bits run down to bit 0, then on to
    // bit 7 of the next byte.
    const std::size_t first = l.start_bit / 8U;
    const std::size_t in_first = l.start_bit % 8U + 1U;
    bytes = first + 1U;
    if (l.length > in_first) bytes += (l.length - in_first + 7U) / 8U;
  }
  return bytes > kMaxPayloadBytes ? 0 : bytes;
}

// Length and value type agree (float needs 32 bits, double 64) and the bits fit some payload.
[[nodiscard]] LATCTL_CODEC_INLINE constexpr bool layout_is_valid(const SignalLayout& l) noexcept {
  if (bytes_needed(l) == 0) return false;
  switch (l.value_type) {
    case ValueType::kInteger: return true;
    case ValueType::kFloat32: return l.length == 32;
    case ValueType::kFloat64: return l.length == 64;
  }
  return false;
}

[[nodiscard]] LATCTL_CODEC_INLINE constexpr bool scaling_is_valid(const SignalDesc& d) noexcept {
  return detail::is_finite(d.factor) && d.factor != 0.0 && detail::is_finite(d.offset);
}

// Raw bits of the signal, right-aligned. Precondition: layout_is_valid(l) and payload.size() >= bytes_needed(l).
[[nodiscard]] constexpr std::uint64_t extract_bits(const SignalLayout& l,
                                                   std::span<const std::uint8_t> payload) noexcept {
  std::uint64_t raw = 0;
  unsigned remaining = l.length;
  if (l.order == ByteOrder::kIntel) {
    std::size_t bit = l.start_bit;
    unsigned shift = 0;
    while (remaining > 0) {
      const unsigned off = static_cast<unsigned>(bit % 8U);
      const unsigned n = (8U - off) < remaining ? (8U - off) : remaining;
      const std::uint64_t chunk = (static_cast<std::uint64_t>(payload[bit / 8U]) >> off) & detail::low_mask(n);
      raw |= chunk << shift;
      shift += n;
      remaining -= n;
      bit += n;
    }
  } else {
    std::size_t byte = l.start_bit / 8U;
    unsigned hi = l.start_bit % 8U;  // bit index of the next (most significant remaining) bit in this byte
    while (remaining > 0) {
      const unsigned n = (hi + 1U) < remaining ? (hi + 1U) : remaining;
      const std::uint64_t chunk = (static_cast<std::uint64_t>(payload[byte]) >> (hi + 1U - n)) & detail::low_mask(n);
      raw = (n >= 64 ? 0 : (raw << n)) | chunk;
      remaining -= n;
      ++byte;
      hi = 7;
    }
  }
  return raw;
}

// Writes the low `length` bits of raw into the payload, leaving every other bit as it was.
// Precondition as for extract_bits.
LATCTL_CODEC_INLINE constexpr void insert_bits(const SignalLayout& l, std::uint64_t raw,
                                               std::span<std::uint8_t> payload) noexcept {
  raw &= detail::low_mask(l.length);
  unsigned remaining = l.length;
  if (l.order == ByteOrder::kIntel) {
    std::size_t bit = l.start_bit;
    while (remaining > 0) {
      const unsigned off = static_cast<unsigned>(bit % 8U);
      const unsigned n = (8U - off) < remaining ? (8U - off) : remaining;
      const auto m = static_cast<std::uint8_t>(detail::low_mask(n) << off);
      const auto v = static_cast<std::uint8_t>((raw & detail::low_mask(n)) << off);
      payload[bit / 8U] = static_cast<std::uint8_t>((payload[bit / 8U] & ~m) | v);
      raw = n >= 64 ? 0 : (raw >> n);
      remaining -= n;
      bit += n;
    }
  } else {
    std::size_t byte = l.start_bit / 8U;
    unsigned hi = l.start_bit % 8U;
    while (remaining > 0) {
      const unsigned n = (hi + 1U) < remaining ? (hi + 1U) : remaining;
      const unsigned shift = hi + 1U - n;
      const auto chunk = (raw >> (remaining - n)) & detail::low_mask(n);
      const auto m = static_cast<std::uint8_t>(detail::low_mask(n) << shift);
      payload[byte] = static_cast<std::uint8_t>((payload[byte] & ~m) | static_cast<std::uint8_t>(chunk << shift));
      remaining -= n;
      ++byte;
      hi = 7;
    }
  }
}

// The raw integer value (sign-extended when signed) as a double, before factor and offset.
[[nodiscard]] constexpr double raw_to_number(const SignalLayout& l, std::uint64_t raw) noexcept {
  switch (l.value_type) {
    case ValueType::kFloat32: return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)));
    case ValueType::kFloat64: return std::bit_cast<double>(raw);
    case ValueType::kInteger: break;
  }
  if (l.is_signed && l.length < 64 && ((raw >> (l.length - 1U)) & 1U) != 0) {
    raw |= ~detail::low_mask(l.length);  // sign-extend
  }
  return l.is_signed ? static_cast<double>(static_cast<std::int64_t>(raw)) : static_cast<double>(raw);
}

enum class DecodeStatus : std::uint8_t {
  kOk,
  kOutOfRange,  // outside the DBC [min|max] (value still given)
  kNotFinite,   // NaN or inf (float types, or an overflowing factor)
  kTruncated,   // payload shorter than the signal's bytes
  kBadLayout,   // descriptor that no payload can satisfy (length 0, float not 32 bits, factor 0, ...)
};

struct DecodeResult {
  double value = 0.0;
  DecodeStatus status = DecodeStatus::kBadLayout;
  [[nodiscard]] constexpr bool ok() const noexcept { return status == DecodeStatus::kOk; }
};

// True when value lies in the DBC range, allowing for the rounding of raw * factor (e.g. 32767 * 0.1).
[[nodiscard]] LATCTL_CODEC_INLINE constexpr bool in_range(const SignalDesc& d, double value) noexcept {
  if (!d.has_range()) return true;
  const double tol = 1e-9 * (detail::abs(d.factor) + detail::abs(d.minimum) + detail::abs(d.maximum));
  return value >= d.minimum - tol && value <= d.maximum + tol;
}

[[nodiscard]] constexpr DecodeResult decode_signal(const SignalDesc& d,
                                                   std::span<const std::uint8_t> payload) noexcept {
  if (!layout_is_valid(d.layout) || !scaling_is_valid(d)) return {0.0, DecodeStatus::kBadLayout};
  if (payload.size() < bytes_needed(d.layout)) return {0.0, DecodeStatus::kTruncated};
  const double v = raw_to_number(d.layout, extract_bits(d.layout, payload)) * d.factor + d.offset;
  if (!detail::is_finite(v)) return {v, DecodeStatus::kNotFinite};
  return {v, in_range(d, v) ? DecodeStatus::kOk : DecodeStatus::kOutOfRange};
}

enum class EncodeStatus : std::uint8_t {
  kOk,
  kNotFinite,  // NaN or inf requested: nothing written
  kTruncated,  // payload too short: nothing written
  kBadLayout,  // descriptor invalid: nothing written
};

struct EncodeResult {
  EncodeStatus status = EncodeStatus::kBadLayout;
  bool saturated = false;  // the value was clamped to the DBC range or to what the raw width can hold
  std::uint64_t raw = 0;   // the bits written (right-aligned)
  [[nodiscard]] constexpr bool ok() const noexcept { return status == EncodeStatus::kOk; }
};

// Physical value -> raw bits, saturating. Integers round half away from zero.
[[nodiscard]] LATCTL_CODEC_INLINE constexpr EncodeResult physical_to_raw(const SignalDesc& d, double value) noexcept {
  if (!layout_is_valid(d.layout) || !scaling_is_valid(d)) return {EncodeStatus::kBadLayout, false, 0};
  if (!detail::is_finite(value)) return {EncodeStatus::kNotFinite, false, 0};
  const SignalLayout& l = d.layout;
  // Saturation is judged with the same tolerance as decoding's range check, so a value decode accepted (e.g. one
  // a hair below min because the DBC offset is rounded to 12 decimals) re-encodes without a saturation report.
  bool saturated = false;
  if (d.has_range()) {
    saturated = !in_range(d, value);
    value = detail::clamp(value, d.minimum, d.maximum);
  }
  double q = (value - d.offset) / d.factor;

  if (l.value_type == ValueType::kFloat32) {
    constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
    if (!(q >= -kMax && q <= kMax)) {
      saturated = true;
      q = q < 0.0 ? -kMax : kMax;
    }
    return {EncodeStatus::kOk, saturated, std::bit_cast<std::uint32_t>(static_cast<float>(q))};
  }
  if (l.value_type == ValueType::kFloat64) {
    if (!detail::is_finite(q)) {
      saturated = true;
      q = q < 0.0 ? std::numeric_limits<double>::lowest() : std::numeric_limits<double>::max();
    }
    return {EncodeStatus::kOk, saturated, std::bit_cast<std::uint64_t>(q)};
  }

  // Integer: the raw interval is the intersection of what the bits hold and what the DBC range allows.
  const double span_bits = l.length >= 64 ? detail::kTwoPow64 : static_cast<double>(std::uint64_t{1} << l.length);
  double raw_lo = l.is_signed ? -span_bits / 2.0 : 0.0;
  double raw_hi = l.is_signed ? span_bits / 2.0 - 1.0 : span_bits - 1.0;
  if (d.has_range()) {
    double a = (d.minimum - d.offset) / d.factor;
    double b = (d.maximum - d.offset) / d.factor;
    if (a > b) {
      const double t = a;
      a = b;
      b = t;
    }
    // A range bound that lies a hair off the raw grid (float noise in the DBC) must not lose a whole step.
    if (a > raw_lo && a < raw_hi) raw_lo = detail::ceil_small(a - 1e-9 * (1.0 + detail::abs(a)));
    if (b < raw_hi && b > raw_lo) raw_hi = detail::floor_small(b + 1e-9 * (1.0 + detail::abs(b)));
  }
  // Clamp before rounding: also keeps every double -> integer conversion below in range. q is finite or
  // +-inf here (value, factor and offset are finite; a tiny factor can overflow the quotient).
  if (q < raw_lo) {
    if (q < raw_lo - 0.5) saturated = true;
    q = raw_lo;
  } else if (q > raw_hi) {
    if (q > raw_hi + 0.5) saturated = true;
    q = raw_hi;
  } else {
    q = detail::round_half_away(q);
    q = detail::clamp(q, raw_lo, raw_hi);
  }
  std::uint64_t raw = 0;
  if (l.is_signed) {
    const std::int64_t s =
        q >= detail::kTwoPow63 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(q);
    raw = static_cast<std::uint64_t>(s);
  } else {
    raw = q >= detail::kTwoPow64 ? ~std::uint64_t{0}
          : q >= detail::kTwoPow63
              ? static_cast<std::uint64_t>(static_cast<std::int64_t>(q - detail::kTwoPow63)) + (std::uint64_t{1} << 63)
              : static_cast<std::uint64_t>(static_cast<std::int64_t>(q));
  }
  return {EncodeStatus::kOk, saturated, raw & detail::low_mask(l.length)};
}

[[nodiscard]] LATCTL_CODEC_INLINE constexpr EncodeResult encode_signal(const SignalDesc& d, double value,
                                                                       std::span<std::uint8_t> payload) noexcept {
  EncodeResult r = physical_to_raw(d, value);
  if (!r.ok()) return r;
  if (payload.size() < bytes_needed(d.layout)) return {EncodeStatus::kTruncated, false, 0};
  insert_bits(d.layout, r.raw, payload);
  return r;
}

}  // namespace latctl::dbc
