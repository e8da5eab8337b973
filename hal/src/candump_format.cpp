// candump line formatter: the frame token and whole `candump -l` lines as can-utils' sprint_canframe and candump
// write them, into caller buffers, no allocation.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "candump_text.hpp"
#include "latctl/hal/candump.hpp"

namespace latctl::hal::candump {
using namespace text;  // NOLINT(google-build-using-namespace): this file's own vocabulary

namespace {

class Out {
 public:
  explicit Out(std::span<char> buf) noexcept : buf_(buf) {}
  void put(char c) noexcept {
    if (n_ < buf_.size()) buf_[n_] = c;
    ++n_;
  }
  void hex_digits(std::uint32_t v, int digits) noexcept {
    for (int shift = (digits - 1) * 4; shift >= 0; shift -= 4) put(kHexUpper[(v >> shift) & 0xFU]);
  }
  void hex_byte(std::uint8_t b) noexcept {
    put(kHexUpper[b >> 4]);
    put(kHexUpper[b & 0xFU]);
  }
  void decimal(std::uint64_t v, int min_digits) noexcept {
    char tmp[20];
    int k = 0;
    do {
      tmp[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    for (int pad = k; pad < min_digits; ++pad) put('0');
    while (k > 0) put(tmp[--k]);
  }
  void text(std::string_view s) noexcept {
    for (char c : s) put(c);
  }
  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  [[nodiscard]] bool fits() const noexcept { return n_ <= buf_.size(); }

 private:
  std::span<char> buf_;
  std::size_t n_ = 0;
};

bool write_frame(const CanFrame& f, Out& o) noexcept {
  if (f.error) {
    if (f.remote || f.fd || f.id > kMaxExtendedId || f.len > 8) return false;
    o.hex_digits(f.id | kCanErrFlag, 8);
  } else if (f.extended) {
    if (f.id > kMaxExtendedId) return false;
    o.hex_digits(f.id, 8);
  } else {
    if (f.id > kMaxStandardId) return false;
    o.hex_digits(f.id, 3);
  }
  o.put('#');
  const bool raw_dlc = f.len8_dlc != 0;
  if (raw_dlc && (f.fd || f.len != 8 || f.len8_dlc < 9 || f.len8_dlc > 15)) return false;
  if (f.remote) {
    if (f.fd || f.len > 8) return false;
    o.put('R');
    if (f.len != 0) o.put(static_cast<char>('0' + f.len));
  } else {
    if (f.fd) {
      if (!is_valid_fd_length(f.len) || f.fd_flags > 0xF) return false;
      o.put('#');
      o.put(kHexUpper[f.fd_flags]);
    } else if (f.len > 8) {
      return false;
    }
    for (std::size_t i = 0; i < f.len; ++i) o.hex_byte(f.data[i]);
  }
  if (raw_dlc) {
    o.put('_');
    o.put(kHexUpper[f.len8_dlc]);
  }
  return true;
}

}  // namespace

std::size_t format_frame(const CanFrame& frame, std::span<char> out) noexcept {
  Out o(out);
  if (!write_frame(frame, o) || !o.fits()) return 0;
  return o.size();
}

namespace {

// "00".."99": two digits per table read instead of a divide-and-store per digit.
struct DigitPairs {
  char text[200];
};
constexpr DigitPairs make_digit_pairs() noexcept {
  DigitPairs d{};
  for (std::size_t k = 0; k < 100; ++k) {
    d.text[2 * k] = static_cast<char>('0' + k / 10);
    d.text[2 * k + 1] = static_cast<char>('0' + k % 10);
  }
  return d;
}
constexpr DigitPairs kDigitPairs = make_digit_pairs();

// `digits` (even) decimal digits of v, zero-padded, at o.
char* put_pairs(char* o, std::uint64_t v, int digits) noexcept {
  for (int k = digits - 2; k >= 0; k -= 2) {
    std::memcpy(o + k, kDigitPairs.text + 2 * (v % 100), 2);
    v /= 100;
  }
  return o + digits;
}

// The common line (classic data frame, 10-digit seconds, microseconds, name padding within the name limit)
// written without per-character bounds checks; the caller has checked that `o` holds kMaxFormattedLine.
std::size_t format_classic_line(const CanFrame& f, std::string_view name, char* const start,
                                const FormatOptions& options, std::uint64_t seconds, std::uint64_t micros) noexcept {
  char* o = start;
  *o++ = '(';
  o = put_pairs(o, seconds, 10);
  *o++ = '.';
  o = put_pairs(o, micros, 6);
  *o++ = ')';
  *o++ = ' ';
  for (std::size_t pad = name.size(); pad < options.interface_width; ++pad) *o++ = ' ';
  std::memcpy(o, name.data(), name.size());
  o += name.size();
  *o++ = ' ';
  const int id_digits = f.extended ? 8 : 3;
  for (int k = id_digits - 1; k >= 0; --k) *o++ = kHexUpper[(f.id >> (4 * k)) & 0xFU];
  *o++ = '#';
  for (std::size_t b = 0; b < f.len; ++b) {
    *o++ = kHexUpper[f.data[b] >> 4];
    *o++ = kHexUpper[f.data[b] & 0xFU];
  }
  if (options.direction == Direction::kReceived) {
    *o++ = ' ';
    *o++ = 'R';
  } else if (options.direction == Direction::kSent) {
    *o++ = ' ';
    *o++ = 'T';
  }
  *o++ = '\n';
  return static_cast<std::size_t>(o - start);
}

}  // namespace

std::size_t format_line(const CanFrame& frame, std::string_view interface_name, std::span<char> out,
                        const FormatOptions& options) noexcept {
  if (frame.timestamp_ns < 0 || !valid_interface_name(interface_name)) return 0;
  if (options.fraction_digits != 6 && options.fraction_digits != 9) return 0;
  {
    const auto ns = static_cast<std::uint64_t>(frame.timestamp_ns);
    const std::uint64_t seconds = ns / 1'000'000'000ULL;
    const bool classic = !frame.fd && !frame.remote && !frame.error && frame.len <= 8 && frame.len8_dlc == 0 &&
                         frame.id <= (frame.extended ? kMaxExtendedId : kMaxStandardId);
    if (classic && options.fraction_digits == 6 && seconds < 10'000'000'000ULL &&
        options.interface_width <= kMaxInterfaceName && out.size() >= kMaxFormattedLine) {
      return format_classic_line(frame, interface_name, out.data(), options, seconds, (ns % 1'000'000'000ULL) / 1000);
    }
  }
  Out o(out);
  const auto ns = static_cast<std::uint64_t>(frame.timestamp_ns);
  const std::uint64_t seconds = ns / 1'000'000'000ULL;
  const std::uint64_t sub_ns = ns % 1'000'000'000ULL;
  o.put('(');
  o.decimal(seconds, 10);  // candump: "%010lu"
  o.put('.');
  if (options.fraction_digits == 6) {
    o.decimal(sub_ns / 1000, 6);  // candump prints tv_usec: truncation, as the kernel's timeval does
  } else {
    o.decimal(sub_ns, 9);
  }
  o.put(')');
  o.put(' ');
  for (std::size_t pad = interface_name.size(); pad < options.interface_width; ++pad) o.put(' ');
  o.text(interface_name);
  o.put(' ');
  if (!write_frame(frame, o)) return 0;
  if (options.direction == Direction::kReceived) o.text(" R");
  if (options.direction == Direction::kSent) o.text(" T");
  o.put('\n');
  if (!o.fits()) return 0;
  return o.size();
}

}  // namespace latctl::hal::candump
