// libFuzzer harness for the candump line parser: the input is split into lines and each is parsed. Beyond "no
// crash, no sanitizer report", it checks three properties and traps when one fails: a parsed frame is always well
// formed; writing it back in candump -l form and parsing that gives the same frame and interface; and the fast
// path (parse_line, and the reader's parse_fast_prefix on the raw buffer) gives exactly the general parser's
// result, field by field, errors and columns included; its SSE2 and portable hex decoders agree.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "latctl/hal/candump.hpp"

namespace cd = latctl::hal::candump;

namespace {

bool same(const latctl::hal::CanFrame& a, const latctl::hal::CanFrame& b) {
  return a.timestamp_ns / 1000 == b.timestamp_ns / 1000 && a.id == b.id && a.extended == b.extended &&
         a.remote == b.remote && a.error == b.error && a.fd == b.fd && a.fd_flags == b.fd_flags && a.len == b.len &&
         a.len8_dlc == b.len8_dlc && a.data == b.data;
}

bool identical(const cd::ParsedLine& a, const cd::ParsedLine& b) {
  const auto& f = a.frame;
  const auto& g = b.frame;
  return a.kind == b.kind && a.interface_name.data() == b.interface_name.data() &&
         a.interface_name.size() == b.interface_name.size() && a.direction == b.direction &&
         a.fraction_digits == b.fraction_digits && a.dropped_frames == b.dropped_frames &&
         a.total_drops == b.total_drops && f.timestamp_ns == g.timestamp_ns && f.id == g.id &&
         f.extended == g.extended && f.remote == g.remote && f.error == g.error && f.fd == g.fd &&
         f.fd_flags == g.fd_flags && f.len == g.len && f.len8_dlc == g.len8_dlc && f.data == g.data;
}

// The reader's one-pass path on a buffer starting at a line: when it claims a line of length L, that line must
// end at the buffer's first '\n' (or the buffer's end) and the general parser must accept it the same way.
void check_prefix(std::string_view buffer) {
  cd::ParsedLine fast;
  const std::size_t len = cd::detail::parse_fast_prefix(buffer.data(), buffer.size(), fast);
  if (len == cd::detail::kNotFast) return;
  const std::size_t nl = buffer.find('\n');
  if (len != (nl == std::string_view::npos ? buffer.size() : nl)) __builtin_trap();
  cd::ParsedLine general;
  if (!cd::detail::parse_line_general(buffer.substr(0, len), general).ok()) __builtin_trap();
  if (!identical(fast, general)) __builtin_trap();
}

// The fast path's two data decoders (SSE2 where built with it, and the portable one) agree on any 16 bytes.
void check_hex16(std::string_view buffer) {
  for (std::size_t at = 0; at + 16 <= buffer.size() && at < 64; ++at) {
    std::uint64_t a = 0;
    std::uint64_t b = 0;
    const std::size_t da = cd::detail::decode_hex16(buffer.data() + at, a);
    const std::size_t db = cd::detail::decode_hex16_swar(buffer.data() + at, b);
    if (da != db || da > 16) __builtin_trap();
    const std::uint64_t keep = da >= 16 ? ~std::uint64_t{0} : (std::uint64_t{1} << (8 * (da / 2))) - 1U;
    if ((a & keep) != (b & keep)) __builtin_trap();
  }
}

void check_line(std::string_view line) {
  cd::ParsedLine p;
  const cd::ParseResult r = cd::parse_line(line, p);
  cd::ParsedLine g;
  const cd::ParseResult rg = cd::detail::parse_line_general(line, g);
  if (r.error != rg.error || r.column != rg.column || !identical(p, g)) __builtin_trap();
  if (!r.ok()) {
    if (r.column > line.size() + 1 && r.error != cd::ParseError::kLineTooLong) __builtin_trap();
    return;
  }
  if (p.kind != cd::LineKind::kFrame) return;
  if (!latctl::hal::is_well_formed(p.frame)) __builtin_trap();
  std::array<char, cd::kMaxFormattedLine> buf{};
  const std::size_t n = cd::format_line(p.frame, p.interface_name, buf);
  if (n == 0) __builtin_trap();  // everything the parser accepts has a candump form
  cd::ParsedLine q;
  if (!cd::parse_line(std::string_view(buf.data(), n), q).ok()) __builtin_trap();
  if (!same(p.frame, q.frame) || p.interface_name != q.interface_name) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  check_hex16(all);
  check_line(all);  // the whole input as one line (embedded newlines and all)
  std::size_t start = 0;
  while (start <= all.size()) {
    const std::size_t nl = all.find('\n', start);
    const std::size_t end = nl == std::string_view::npos ? all.size() : nl;
    check_line(all.substr(start, end - start));
    check_prefix(all.substr(start));
    if (nl == std::string_view::npos) break;
    start = nl + 1;
  }
  return 0;
}
