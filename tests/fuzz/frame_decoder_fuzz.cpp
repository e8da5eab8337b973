// libFuzzer harness for the run-time codec engine on arbitrary descriptors and bytes. The input supplies the
// layout, scaling, range, a payload and a value. Beyond "no crash / no UB", it traps when a property fails:
// insert_bits then extract_bits gives the raw value back and leaves every other bit alone; decode of a valid
// layout never reads past the payload it is given; encode never writes when it reports failure; and an unsaturated
// encode of a decoded in-range value reproduces the same bits.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "latctl/dbc/codec.hpp"

namespace dbc = latctl::dbc;

namespace {
struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  template <typename T>
  T take() {
    T v{};
    const std::size_t k = n < sizeof(T) ? n : sizeof(T);
    std::memcpy(&v, p, k);
    p += k;
    n -= k;
    return v;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader r{data, size};
  dbc::SignalDesc d;
  d.layout.start_bit = static_cast<std::uint16_t>(r.take<std::uint16_t>() % 600);
  d.layout.length = static_cast<std::uint8_t>(r.take<std::uint8_t>() % 70);
  const auto flags = r.take<std::uint8_t>();
  d.layout.order = (flags & 1U) ? dbc::ByteOrder::kMotorola : dbc::ByteOrder::kIntel;
  d.layout.is_signed = (flags & 2U) != 0;
  d.layout.value_type = static_cast<dbc::ValueType>((flags >> 2U) % 3U);
  d.factor = r.take<double>();
  d.offset = r.take<double>();
  d.minimum = r.take<double>();
  d.maximum = r.take<double>();
  const double value = r.take<double>();
  const auto payload_len = static_cast<std::size_t>(r.take<std::uint8_t>() % 65);
  std::array<std::uint8_t, 64> payload{};
  for (std::size_t i = 0; i < payload_len; ++i) payload[i] = r.take<std::uint8_t>();
  const std::span<std::uint8_t> p(payload.data(), payload_len);

  const dbc::DecodeResult dec = dbc::decode_signal(d, p);
  const bool valid = dbc::layout_is_valid(d.layout) && dbc::scaling_is_valid(d);
  if (!valid && dec.status != dbc::DecodeStatus::kBadLayout) __builtin_trap();
  if (valid && dbc::bytes_needed(d.layout) > payload_len && dec.status != dbc::DecodeStatus::kTruncated)
    __builtin_trap();

  if (valid && dbc::bytes_needed(d.layout) <= payload_len) {
    // Raw bits: insert/extract are inverse and touch only the signal's bits.
    const std::uint64_t raw = dbc::extract_bits(d.layout, p);
    const std::uint64_t mask = dbc::detail::low_mask(d.layout.length);
    if ((raw & ~mask) != 0) __builtin_trap();
    std::array<std::uint8_t, 64> copy = payload;
    const std::uint64_t other = ~raw & mask;
    dbc::insert_bits(d.layout, other, std::span<std::uint8_t>(copy.data(), payload_len));
    if (dbc::extract_bits(d.layout, std::span<const std::uint8_t>(copy.data(), payload_len)) != other) __builtin_trap();
    dbc::insert_bits(d.layout, raw, std::span<std::uint8_t>(copy.data(), payload_len));
    if (copy != payload) __builtin_trap();

    // Integers: re-encoding an in-range decoded value reproduces the raw bits, where doubles can hold the
    // scaled grid exactly enough to invert: raw * factor + offset and back errs by ~3 ulp of raw, so up to 40-bit
    // raws (error < 1e-3 step) and moderate factors. Beyond that (e.g. 52-bit raws) an off-by-one step is the
    // double arithmetic's limit, not a codec fault.
    if (d.layout.value_type == dbc::ValueType::kInteger && dec.status == dbc::DecodeStatus::kOk &&
        d.layout.length <= 40 && dbc::detail::abs(d.factor) >= 1e-6 && dbc::detail::abs(d.factor) <= 1e6 &&
        dbc::detail::abs(d.offset) <= 1e6 && !d.has_range()) {
      const dbc::EncodeResult enc = dbc::physical_to_raw(d, dec.value);
      if (!enc.ok() || enc.saturated || enc.raw != raw) __builtin_trap();
    }
  }

  std::array<std::uint8_t, 64> before = payload;
  const dbc::EncodeResult enc = dbc::encode_signal(d, value, p);
  if (!enc.ok() && payload != before) __builtin_trap();
  if (enc.ok() && (enc.raw & ~dbc::detail::low_mask(d.layout.length)) != 0) __builtin_trap();
  return 0;
}
