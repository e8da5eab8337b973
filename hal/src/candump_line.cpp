// candump line parser: pure functions over string views, no allocation (the formatter is candump_format.cpp).
// The accepted and written forms follow can-utils lib.c (parse_canframe / sprint_canframe) and candump.c.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string_view>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "candump_text.hpp"
#include "latctl/hal/candump.hpp"

namespace latctl::hal::candump {
using namespace text;  // NOLINT(google-build-using-namespace): this file's own vocabulary
namespace {

ParseResult fail(ParseError error, std::size_t index) noexcept { return {error, index + 1}; }

std::size_t skip_blanks(std::string_view s, std::size_t i) noexcept {
  while (i < s.size() && is_blank(s[i])) ++i;
  return i;
}
std::size_t token_end(std::string_view s, std::size_t i) noexcept {
  while (i < s.size() && !is_blank(s[i])) ++i;
  return i;
}

// Parses hex byte pairs from `s` (offset `base` in the line) into data, with can-utils' optional '.' before
// each byte. Stops at the end or at `stop` (the raw-DLC delimiter '_' for classic frames). Returns the index
// just past the data in `end`.
ParseResult parse_data(std::string_view s, std::size_t base, std::size_t max_bytes, std::uint8_t* data,
                       std::uint8_t& len, std::size_t& end) noexcept {
  std::size_t i = 0;
  std::size_t count = 0;
  while (i < s.size()) {
    if (s[i] == '.') {
      ++i;
      if (i >= s.size()) break;
    }
    if (s[i] == '_') break;
    const int hi = hex_value(s[i]);
    if (hi < 0) return fail(ParseError::kBadDataDigit, base + i);
    if (i + 1 >= s.size()) return fail(ParseError::kOddDataDigits, base + i);
    const int lo = hex_value(s[i + 1]);
    if (lo < 0) {
      return fail(s[i + 1] == '_' || s[i + 1] == '.' ? ParseError::kOddDataDigits : ParseError::kBadDataDigit,
                  base + i + 1);
    }
    if (count >= max_bytes) return fail(ParseError::kTooManyDataBytes, base + i);
    data[count++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  len = static_cast<std::uint8_t>(count);
  end = i;
  return {};
}

// "_X" after an 8-byte classic payload (or "R8"): the raw DLC 9..F.
ParseResult parse_raw_dlc(std::string_view s, std::size_t i, std::size_t base, std::uint8_t len,
                          std::uint8_t& len8_dlc) noexcept {
  if (i >= s.size()) return {};
  if (s[i] != '_') return fail(ParseError::kTrailingText, base + i);
  if (len != 8) return fail(ParseError::kBadRawDlc, base + i);
  if (i + 2 != s.size()) return fail(ParseError::kBadRawDlc, base + i);
  const int dlc = hex_value(s[i + 1]);
  if (dlc < 9) return fail(ParseError::kBadRawDlc, base + i + 1);
  len8_dlc = static_cast<std::uint8_t>(dlc);
  return {};
}

// CAN XL: "PPPPP#FF:SS:AAAAAAAA#<data>" (lib.c). Validated, then reported as kCanXl.
ParseResult check_can_xl(std::string_view rest, std::size_t base) noexcept {
  if (rest.size() < 15 || rest[2] != ':' || rest[5] != ':' || rest[14] != '#') {
    return fail(ParseError::kBadIdLength, base);
  }
  for (std::size_t i = 0; i < 14; ++i) {
    if (i == 2 || i == 5) continue;
    if (hex_value(rest[i]) < 0) return fail(ParseError::kBadDataDigit, base + i);
  }
  const std::string_view data = rest.substr(15);
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data[i] == '.') continue;
    if (hex_value(data[i]) < 0) return fail(ParseError::kBadDataDigit, base + 15 + i);
  }
  return {};
}

ParseResult parse_frame(std::string_view tok, std::size_t base, ParsedLine& out) noexcept {
  CanFrame& f = out.frame;
  const std::size_t hash = tok.find('#');
  if (hash == std::string_view::npos) return fail(ParseError::kMissingHash, base + tok.size() - 1);
  if (hash != 3 && hash != 5 && hash != 8) return fail(ParseError::kBadIdLength, base);
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(tok[i]);
    if (v < 0) return fail(ParseError::kBadIdDigit, base + i);
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  const std::string_view rest = tok.substr(hash + 1);
  const std::size_t rest_base = base + hash + 1;
  if (hash == 5) {
    const ParseResult xl = check_can_xl(rest, rest_base);
    if (xl.ok()) out.kind = LineKind::kCanXl;
    return xl;
  }
  if (hash == 3) {
    if (id > kMaxStandardId) return fail(ParseError::kStandardIdTooLarge, base);
    f.id = id;
  } else {
    if ((id & kCanIdFlagBits) != 0) return fail(ParseError::kExtendedIdFlags, base);
    if ((id & kCanErrFlag) != 0) {
      f.error = true;
      f.id = id & kMaxExtendedId;
    } else {
      f.extended = true;
      f.id = id;
    }
  }

  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if (f.error) return fail(ParseError::kErrorFrameForm, rest_base);
    f.remote = true;
    if (rest.size() == 1) return {};
    const char d = rest[1];
    if (!is_digit(d) || d > '8') return fail(ParseError::kBadRemote, rest_base + 1);
    f.len = static_cast<std::uint8_t>(d - '0');
    if (rest.size() == 2) return {};
    if (rest[2] != '_') return fail(ParseError::kBadRemote, rest_base + 2);
    return parse_raw_dlc(rest, 2, rest_base, f.len, f.len8_dlc);
  }

  if (!rest.empty() && rest[0] == '#') {
    if (f.error) return fail(ParseError::kErrorFrameForm, rest_base);
    if (rest.size() < 2 || hex_value(rest[1]) < 0) return fail(ParseError::kBadFdFlags, rest_base + 1);
    f.fd = true;
    f.fd_flags = static_cast<std::uint8_t>(hex_value(rest[1]));
    std::size_t end = 0;
    const ParseResult r = parse_data(rest.substr(2), rest_base + 2, 64, f.data.data(), f.len, end);
    if (!r.ok()) return r;
    if (end != rest.size() - 2) return fail(ParseError::kBadDataDigit, rest_base + 2 + end);
    if (!is_valid_fd_length(f.len)) return fail(ParseError::kBadFdLength, rest_base + 2);
    return {};
  }

  std::size_t end = 0;
  const ParseResult r = parse_data(rest, rest_base, 8, f.data.data(), f.len, end);
  if (!r.ok()) return r;
  return parse_raw_dlc(rest, end, rest_base, f.len, f.len8_dlc);
}

// Reads an unsigned decimal (old candump wrote DROPCOUNT with %d, so a leading '-' wraps like the C cast).
bool parse_u32(std::string_view s, std::size_t& i, std::uint32_t& value) noexcept {
  bool negative = false;
  if (i < s.size() && s[i] == '-') {
    negative = true;
    ++i;
  }
  const std::size_t start = i;
  std::uint64_t v = 0;
  while (i < s.size() && is_digit(s[i])) {
    v = v * 10 + static_cast<std::uint64_t>(s[i] - '0');
    if (v > 0xFFFFFFFFULL) return false;
    ++i;
  }
  if (i == start) return false;
  const auto u = static_cast<std::uint32_t>(v);
  value = negative ? static_cast<std::uint32_t>(0U - u) : u;
  return true;
}

bool consume(std::string_view s, std::size_t& i, std::string_view literal) noexcept {
  if (s.substr(i, literal.size()) != literal) return false;
  i += literal.size();
  return true;
}

// "DROPCOUNT: dropped %u CAN frame%s on '%s' socket (total drops %u)"
ParseResult parse_dropcount(std::string_view s, ParsedLine& out) noexcept {
  std::size_t i = 0;
  if (!consume(s, i, "DROPCOUNT: dropped ")) return fail(ParseError::kBadDropCount, i);
  if (!parse_u32(s, i, out.dropped_frames)) return fail(ParseError::kBadDropCount, i);
  if (!consume(s, i, " CAN frame")) return fail(ParseError::kBadDropCount, i);
  if (i < s.size() && s[i] == 's') ++i;
  if (!consume(s, i, " on '")) return fail(ParseError::kBadDropCount, i);
  const std::size_t name_start = i;
  const std::size_t quote = s.find('\'', i);
  if (quote == std::string_view::npos || quote == name_start) return fail(ParseError::kBadDropCount, i);
  out.interface_name = s.substr(name_start, quote - name_start);
  i = quote;
  if (!consume(s, i, "' socket (total drops ")) return fail(ParseError::kBadDropCount, i);
  if (!parse_u32(s, i, out.total_drops)) return fail(ParseError::kBadDropCount, i);
  if (!consume(s, i, ")")) return fail(ParseError::kBadDropCount, i);
  if (skip_blanks(s, i) != s.size()) return fail(ParseError::kTrailingText, i);
  out.kind = LineKind::kDropCount;
  return {};
}

ParseResult parse_timestamp(std::string_view s, std::size_t& i, ParsedLine& out) noexcept {
  // s[0] == '('
  i = 1;
  std::int64_t seconds = 0;
  const std::size_t sec_start = i;
  while (i < s.size() && is_digit(s[i])) {
    seconds = seconds * 10 + (s[i] - '0');
    if (seconds > kMaxSeconds) return fail(ParseError::kBadTimestamp, i);
    ++i;
  }
  if (i == sec_start || i >= s.size() || s[i] != '.') return fail(ParseError::kBadTimestamp, i);
  ++i;
  const std::size_t frac_start = i;
  std::int64_t fraction = 0;
  while (i < s.size() && is_digit(s[i]) && i - frac_start < 10) {
    fraction = fraction * 10 + (s[i] - '0');
    ++i;
  }
  const std::size_t digits = i - frac_start;
  if (i < s.size() && s[i] != ')' && !is_digit(s[i])) return fail(ParseError::kBadTimestamp, i);
  if (digits != 6 && digits != 9) return fail(ParseError::kBadFractionDigits, frac_start);
  if (i >= s.size() || s[i] != ')') return fail(ParseError::kBadTimestamp, i);
  ++i;
  out.fraction_digits = static_cast<std::uint8_t>(digits);
  out.frame.timestamp_ns = seconds * kNsPerS + (digits == 6 ? fraction * 1000 : fraction);
  return {};
}

// 256-entry tables: one load per character instead of a chain of range compares.
struct CharTables {
  std::int8_t hex[256];  // 0..15, or -1
  bool interface[256];   // is_interface_char
};
constexpr CharTables make_tables() noexcept {
  CharTables t{};
  for (int c = 0; c < 256; ++c) {
    t.hex[c] = static_cast<std::int8_t>(hex_value(static_cast<char>(c)));
    t.interface[c] = is_interface_char(static_cast<char>(c));
  }
  return t;
}
constexpr CharTables kTables = make_tables();

constexpr int hex_at(const char* p) noexcept { return kTables.hex[static_cast<unsigned char>(*p)]; }

#if !defined(__SSE2__)  // the SSE2 timestamp path below replaces it
// Eight ASCII digits at p, little-endian SWAR (the digit check and the pairwise multiply-add are the well-known
// 8-digits-at-once scheme); false when any byte is not a digit.
inline bool eight_digits(std::uint64_t v, std::uint64_t& value) noexcept {
  if ((((v & 0xF0F0F0F0F0F0F0F0ULL) | (((v + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) >> 4U)) !=
       0x3333333333333333ULL)) {
    return false;
  }
  v -= 0x3030303030303030ULL;
  v = v * 10U + (v >> 8U);  // byte pairs -> 0..99 in every other byte
  value = (((v & 0x000000FF000000FFULL) * (100U + (1000000ULL << 32U))) +
           (((v >> 16U) & 0x000000FF000000FFULL) * (1U + (10000ULL << 32U)))) >>
          32U;
  return true;
}
#endif

constexpr std::uint64_t kHigh = 0x8080808080808080ULL;  // bit 7 of every byte
constexpr std::uint64_t kOnes = 0x0101010101010101ULL;

// Bit 7 of each byte set where (byte & 0x7F) >= k, for k <= 0x80: OR-ing in bit 7 keeps the subtraction from
// borrowing across bytes.
constexpr std::uint64_t bytes_at_least(std::uint64_t x, std::uint64_t k) noexcept {
  return ((x | kHigh) - k * kOnes) & kHigh;
}

// Bit 7 of each byte set where the byte is an ASCII hex digit: '0'..'9', or 'A'..'F' / 'a'..'f' (| 0x20 folds
// the upper-case letters, and maps nothing else into 'a'..'f').
constexpr std::uint64_t hex_bytes(std::uint64_t x) noexcept {
  const std::uint64_t ascii = ~x & kHigh;
  const std::uint64_t digit = bytes_at_least(x, 0x30) & ~bytes_at_least(x, 0x3A);
  const std::uint64_t folded = x | (0x20 * kOnes);
  const std::uint64_t letter = bytes_at_least(folded, 0x61) & ~bytes_at_least(folded, 0x67);
  return ascii & (digit | letter);
}

// Eight hex characters (little-endian word, first character lowest) -> their four bytes in the low 32 bits.
// Non-hex bytes give garbage that the caller masks off.
constexpr std::uint64_t pack_hex_pairs(std::uint64_t x) noexcept {
  // '0'..'9' -> low nibble; letters have bit 6 set and low nibble 1..6: + 9.
  const std::uint64_t v = (x & (0x0F * kOnes)) + ((x >> 6U) & kOnes) * 9U;
  std::uint64_t t = ((v << 4U) | (v >> 8U)) & 0x00FF00FF00FF00FFULL;  // (first << 4) | second in even bytes
  t = (t | (t >> 8U)) & 0x0000FFFF0000FFFFULL;
  t = (t | (t >> 16U)) & 0x00000000FFFFFFFFULL;
  return t;
}

inline std::uint64_t load8(const char* p) noexcept {
  std::uint64_t v = 0;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

namespace detail {

std::size_t decode_hex16_swar(const char* q, std::uint64_t& packed) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    const std::uint64_t a = load8(q);
    const std::uint64_t b = load8(q + 8);
    const std::uint64_t not_hex_a = ~hex_bytes(a) & kHigh;
    const std::uint64_t not_hex_b = ~hex_bytes(b) & kHigh;
    packed = pack_hex_pairs(a) | (pack_hex_pairs(b) << 32U);
    if (not_hex_a != 0) return static_cast<std::size_t>(std::countr_zero(not_hex_a)) / 8;
    if (not_hex_b != 0) return 8 + static_cast<std::size_t>(std::countr_zero(not_hex_b)) / 8;
    return 16;
  } else {
    std::size_t k = 0;
    packed = 0;
    for (; k < 16 && hex_at(q + k) >= 0; ++k) {
      packed |= static_cast<std::uint64_t>(hex_at(q + k)) << (8 * (k / 2) + ((k & 1U) != 0 ? 0 : 4));
    }
    return k;
  }
}

namespace {
// Inlined into the fast path (a call there cost a tenth of the decode); detail::decode_hex16 is its tested face.
#if defined(__GNUC__)
[[gnu::always_inline]]
#endif
inline std::size_t
decode_hex16_inline(const char* q, std::uint64_t& packed) noexcept {
#if defined(__SSE2__)
  // The same in SSE2 (baseline on x86-64): range compares on all 16 bytes, one mask, one pack. Signed compares
  // leave bytes >= 0x80 out of every range, as the scalar table does.
  const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
  const __m128i digit =
      _mm_and_si128(_mm_cmpgt_epi8(x, _mm_set1_epi8('0' - 1)), _mm_cmplt_epi8(x, _mm_set1_epi8('9' + 1)));
  const __m128i folded = _mm_or_si128(x, _mm_set1_epi8(0x20));
  const __m128i letter =
      _mm_and_si128(_mm_cmpgt_epi8(folded, _mm_set1_epi8('a' - 1)), _mm_cmplt_epi8(folded, _mm_set1_epi8('f' + 1)));
  const auto hex = static_cast<unsigned>(_mm_movemask_epi8(_mm_or_si128(digit, letter)));
  // Nibble value: low four bits, + 9 for letters (bit 6 set); 16-bit shifts keep each byte's bits in its byte
  // after the masks.
  const __m128i alpha = _mm_and_si128(_mm_srli_epi16(x, 6), _mm_set1_epi8(1));
  const __m128i v = _mm_add_epi8(_mm_and_si128(x, _mm_set1_epi8(0x0F)), _mm_add_epi8(alpha, _mm_slli_epi16(alpha, 3)));
  // Each 16-bit lane holds (first, second) characters: (first << 4) | second in its low byte, then pack.
  const __m128i pairs = _mm_and_si128(_mm_or_si128(_mm_slli_epi16(v, 4), _mm_srli_epi16(v, 8)), _mm_set1_epi16(0x00FF));
  packed = static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_packus_epi16(pairs, pairs)));
  const unsigned not_hex = ~hex & 0xFFFFU;
  return not_hex != 0 ? static_cast<std::size_t>(std::countr_zero(not_hex)) : 16;
#else
  return decode_hex16_swar(q, packed);
#endif
}
}  // namespace

std::size_t decode_hex16(const char* q, std::uint64_t& packed) noexcept { return decode_hex16_inline(q, packed); }

#if defined(__SSE2__)
namespace {
// "(SSSSSSSSSS.FFFFFF": p[1..10] seconds, p[12..17] fraction (p[11] == '.' is the caller's check). Sixteen bytes
// from p + 1 hold s1..s10, '.', f1..f5: one digit check for all (the '.' lane zeroed), then two multiply-add
// steps turn digit pairs into 2- and 4-digit groups; f1 and f6 come from single bytes.
[[gnu::always_inline]] inline bool timestamp_sse2(const char* p, std::int64_t& seconds,
                                                  std::int64_t& fraction_ns) noexcept {
  __m128i x = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 1)), _mm_set1_epi8('0'));
  x = _mm_and_si128(x, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, -1, -1, -1, -1, -1));
  const __m128i nine = _mm_set1_epi8(9);
  const auto f6 = static_cast<unsigned>(p[17] - '0');
  if (_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(x, nine), nine)) != 0xFFFF || f6 > 9) return false;
  const __m128i zero = _mm_setzero_si128();
  const __m128i tens = _mm_setr_epi16(10, 1, 10, 1, 10, 1, 10, 1);
  // 32-bit lanes: s1s2 s3s4 s5s6 s7s8 | s9s10 f1 f2f3 f4f5, packed to 16 bits.
  const __m128i pairs = _mm_packs_epi32(_mm_madd_epi16(_mm_unpacklo_epi8(x, zero), tens),
                                        _mm_madd_epi16(_mm_unpackhi_epi8(x, zero), tens));
  // s1..s4, s5..s8, s9s10 alone (f1 weighted 0), f2..f5.
  const __m128i groups = _mm_madd_epi16(pairs, _mm_setr_epi16(100, 1, 100, 1, 1, 0, 100, 1));
  const auto g0 = static_cast<std::int64_t>(_mm_cvtsi128_si32(groups));
  const auto g1 = static_cast<std::int64_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(groups, 1)));
  const auto g2 = static_cast<std::int64_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(groups, 2)));
  const auto g3 = static_cast<std::int64_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(groups, 3)));
  seconds = g0 * 1'000'000 + g1 * 100 + g2;
  const auto f1 = static_cast<std::int64_t>(p[12] - '0');
  fraction_ns = (f1 * 100'000 + g3 * 10 + static_cast<std::int64_t>(f6)) * 1000;
  return true;
}
}  // namespace
#endif

// "(SSSSSSSSSS.FFFFFF) NAME III#DD..." or "... IIIIIIII#DD..." at the start of [p, p + n), ending at the first
// '\n' (optionally after one '\r') or at n: exactly the lines the general parser accepts as a classic data frame
// in candump -l form. Returns the line's length up to its '\n', or kNotFast before `out` means anything.
std::size_t parse_fast_frame(const char* p, std::size_t n, CanFrame& f, std::string_view& name) noexcept {
  // '(' 10 '.' 6 ')' ' ' name(>=1) ' ' III '#'
  if (n < 26 || p[0] != '(' || p[11] != '.' || p[18] != ')' || p[19] != ' ') return kNotFast;
  std::int64_t seconds = 0;
  std::int64_t fraction_ns = 0;
#if defined(__SSE2__)
  if (!timestamp_sse2(p, seconds, fraction_ns)) return kNotFast;
#else
  if constexpr (std::endian::native == std::endian::little) {
    std::uint64_t hi8 = 0;
    std::uint64_t frac = 0;
    // Fraction: bytes 12..19 are 6 digits, ')' and ' '; the last two become '0', so the value is fraction * 100.
    if (!eight_digits(load8(p + 1), hi8) ||
        !eight_digits((load8(p + 12) & 0x0000FFFFFFFFFFFFULL) | 0x3030000000000000ULL, frac)) {
      return kNotFast;
    }
    const auto d9 = static_cast<unsigned>(p[9] - '0');
    const auto d10 = static_cast<unsigned>(p[10] - '0');
    if (d9 > 9 || d10 > 9) return kNotFast;
    seconds = static_cast<std::int64_t>(hi8 * 100U + d9 * 10U + d10);
    fraction_ns = static_cast<std::int64_t>(frac * 10U);
  } else {
    for (std::size_t k = 1; k <= 10; ++k) {
      const auto d = static_cast<unsigned>(p[k] - '0');
      if (d > 9) return kNotFast;
      seconds = seconds * 10 + d;
    }
    for (std::size_t k = 12; k <= 17; ++k) {
      const auto d = static_cast<unsigned>(p[k] - '0');
      if (d > 9) return kNotFast;
      fraction_ns = fraction_ns * 10 + d;
    }
    fraction_ns *= 1000;
  }
#endif
  if (seconds > kMaxSeconds) return kNotFast;
  std::size_t i = 20;
  const std::size_t name_limit = n < 20 + kMaxInterfaceName ? n : 20 + kMaxInterfaceName;
  while (i < name_limit && kTables.interface[static_cast<unsigned char>(p[i])]) ++i;
  if (i == 20 || i >= n || p[i] != ' ') return kNotFast;  // empty, too long, bad character or not one blank
  const std::size_t name_end = i;
  ++i;
  std::size_t id_digits = 0;
  if (i + 3 < n && p[i + 3] == '#') {
    id_digits = 3;
  } else if (i + 8 < n && p[i + 8] == '#') {
    id_digits = 8;
  } else {
    return kNotFast;
  }
  std::uint32_t id = 0;
  for (std::size_t k = 0; k < id_digits; ++k) {
    const int v = hex_at(p + i + k);
    if (v < 0) return kNotFast;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  i += id_digits + 1;
  // Data: hex pairs up to the first non-hex character.
  std::uint8_t bytes[8] = {};
  std::size_t count = 0;
  std::size_t j = i;
  if (n - i > 16) {
    // 16 characters at once, without a branch per byte (the varying length mispredicted the byte loop's exit).
    std::uint64_t packed = 0;
    const std::size_t digits = decode_hex16_inline(p + i, packed);
    if (digits == 16 && hex_at(p + i + 16) >= 0) return kNotFast;  // more than 8 bytes
    if ((digits & 1U) != 0) return kNotFast;
    count = digits / 2;
    const std::uint64_t keep = count == 8 ? ~std::uint64_t{0} : (std::uint64_t{1} << (8 * count)) - 1U;
    const std::uint64_t kept = packed & keep;
    for (std::size_t b = 0; b < sizeof bytes; ++b) bytes[b] = static_cast<std::uint8_t>(kept >> (8 * b));
    j = i + digits;
  } else {
    while (j < n) {
      const int hi = hex_at(p + j);
      if (hi < 0) break;
      if (j + 1 >= n || count == 8) return kNotFast;  // odd digit count, or more than 8 bytes
      const int lo = hex_at(p + j + 1);
      if (lo < 0) return kNotFast;
      bytes[count++] = static_cast<std::uint8_t>((hi << 4) | lo);
      j += 2;
    }
  }
  std::size_t length = 0;
  if (j == n || p[j] == '\n') {
    length = j;
  } else if (p[j] == '\r' && (j + 1 == n || p[j + 1] == '\n')) {
    length = j + 1;
  } else {
    return kNotFast;
  }
  if (id_digits == 3 ? id > kMaxStandardId : (id & (kCanIdFlagBits | kCanErrFlag)) != 0) return kNotFast;

  // Field by field rather than `f = CanFrame{}`: GCC turns such a copy into `rep stos` + `rep movs`, whose
  // start-up cost was a quarter of the whole parse.
  std::memcpy(f.data.data(), bytes, sizeof bytes);
  std::memset(f.data.data() + sizeof bytes, 0, f.data.size() - sizeof bytes);
  f.timestamp_ns = seconds * kNsPerS + fraction_ns;
  f.id = id;
  f.extended = id_digits == 8;
  f.remote = false;
  f.error = false;
  f.fd = false;
  f.fd_flags = 0;
  f.len = static_cast<std::uint8_t>(count);
  f.len8_dlc = 0;
  name = std::string_view(p + 20, name_end - 20);
  return length;
}

std::size_t parse_fast_prefix(const char* p, std::size_t n, ParsedLine& out) noexcept {
  const std::size_t length = parse_fast_frame(p, n, out.frame, out.interface_name);
  if (length == kNotFast) return kNotFast;
  out.kind = LineKind::kFrame;
  out.direction = Direction::kUnknown;
  out.fraction_digits = 6;
  out.dropped_frames = 0;
  out.total_drops = 0;
  return length;
}

bool parse_line_fast(std::string_view line, ParsedLine& out) noexcept {
  const std::size_t len = parse_fast_prefix(line.data(), line.size(), out);
  // The prefix ends at the first '\n': the whole of `line` must be that one line (plus at most its '\n').
  return len != kNotFast && (len == line.size() || len + 1 == line.size());
}

ParseResult parse_line_general(std::string_view line, ParsedLine& out) noexcept {
  out = ParsedLine{};
  if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.size() > kMaxLineLength) return fail(ParseError::kLineTooLong, kMaxLineLength);
  if (skip_blanks(line, 0) == line.size()) {
    out.kind = LineKind::kBlank;
    return {};
  }
  if (line.front() == 'D') return parse_dropcount(line, out);
  if (line.front() != '(') return fail(ParseError::kBadTimestamp, 0);

  std::size_t i = 0;
  if (const ParseResult ts = parse_timestamp(line, i, out); !ts.ok()) return ts;

  if (i >= line.size() || !is_blank(line[i])) return fail(ParseError::kMissingInterface, i);
  i = skip_blanks(line, i);
  const std::size_t name_start = i;
  i = token_end(line, i);
  if (i == name_start) return fail(ParseError::kMissingInterface, i);
  const std::string_view name = line.substr(name_start, i - name_start);

  const std::size_t frame_start = skip_blanks(line, i);
  if (frame_start == line.size()) {
    // "(t) 123#11": the frame text sits where the name belongs.
    return fail(name.find('#') != std::string_view::npos ? ParseError::kMissingInterface : ParseError::kMissingFrame,
                frame_start == i ? i : frame_start);
  }
  if (name.size() > kMaxInterfaceName) return fail(ParseError::kInterfaceTooLong, name_start);
  for (std::size_t k = 0; k < name.size(); ++k) {
    if (name[k] == '#') return fail(ParseError::kMissingInterface, name_start);
    if (!is_interface_char(name[k])) return fail(ParseError::kBadInterfaceName, name_start + k);
  }
  out.interface_name = name;
  out.kind = LineKind::kFrame;

  const std::size_t frame_end = token_end(line, frame_start);
  if (const ParseResult fr = parse_frame(line.substr(frame_start, frame_end - frame_start), frame_start, out);
      !fr.ok()) {
    out.kind = LineKind::kBlank;
    return fr;
  }

  i = skip_blanks(line, frame_end);
  if (i < line.size()) {
    const std::size_t dir_end = token_end(line, i);
    if (dir_end - i != 1 || (line[i] != 'R' && line[i] != 'T')) return fail(ParseError::kBadDirection, i);
    out.direction = line[i] == 'R' ? Direction::kReceived : Direction::kSent;
    i = skip_blanks(line, dir_end);
    if (i < line.size()) return fail(ParseError::kTrailingText, i);
  }
  return {};
}

}  // namespace detail

ParseResult parse_line(std::string_view line, ParsedLine& out) noexcept {
  if (detail::parse_line_fast(line, out)) return {};
  return detail::parse_line_general(line, out);
}

const char* describe(ParseError error) noexcept {
  switch (error) {
    case ParseError::kNone: return "no error";
    case ParseError::kLineTooLong: return "line too long";
    case ParseError::kBadTimestamp: return "expected a timestamp \"(seconds.fraction)\"";
    case ParseError::kBadFractionDigits: return "timestamp fraction must have 6 or 9 digits";
    case ParseError::kMissingInterface: return "missing interface name after the timestamp";
    case ParseError::kInterfaceTooLong: return "interface name longer than 15 characters";
    case ParseError::kBadInterfaceName: return "interface name has a control character, '/' or ':'";
    case ParseError::kMissingFrame: return "missing frame after the interface name";
    case ParseError::kMissingHash: return "frame has no '#' between id and data";
    case ParseError::kBadIdLength: return "id must be 3 (11-bit) or 8 (29-bit / error) hex digits";
    case ParseError::kBadIdDigit: return "id has a non-hex digit";
    case ParseError::kStandardIdTooLarge: return "3-digit (11-bit) id above 7FF";
    case ParseError::kExtendedIdFlags: return "8-digit id has flag bits 30/31 set";
    case ParseError::kBadRemote: return "remote frame: only 'R', 'R<dlc 0-8>' or 'R8_<9-F>' allowed";
    case ParseError::kBadFdFlags: return "CAN FD frame: '##' must be followed by one hex flags digit";
    case ParseError::kBadDataDigit: return "data has a non-hex digit";
    case ParseError::kOddDataDigits: return "data has an odd number of hex digits";
    case ParseError::kTooManyDataBytes: return "too many data bytes (8 classic/error, 64 CAN FD)";
    case ParseError::kBadFdLength: return "CAN FD payload length that no DLC encodes";
    case ParseError::kBadRawDlc: return "raw DLC suffix '_X' needs 8 data bytes and X in 9..F";
    case ParseError::kErrorFrameForm: return "error frame written as remote or CAN FD frame";
    case ParseError::kBadDirection: return "text after the frame must be the direction 'R' or 'T'";
    case ParseError::kTrailingText: return "unexpected text after the frame";
    case ParseError::kBadDropCount: return "malformed DROPCOUNT line";
  }
  return "unknown error";
}

}  // namespace latctl::hal::candump
