// parse_line's fast path against the general parser: on every line of the real RAV4 log and on 57 615
// lines made by editing, deleting and inserting single characters of hand-written lines of every form, the
// result (error, column, every field of ParsedLine) must be the general parser's. The expected values are the
// general parser's by construction: that parser is specified and tested on its own in candump_line_test.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "latctl/hal/candump.hpp"
#include "support/test_paths.hpp"

namespace cd = latctl::hal::candump;

namespace {

// Empty when identical, else what differs.
std::string differences(std::string_view line) {
  cd::ParsedLine g;
  cd::ParsedLine f;
  const cd::ParseResult rg = cd::detail::parse_line_general(line, g);
  const cd::ParseResult rf = cd::parse_line(line, f);
  std::string d;
  if (rg.error != rf.error) d += " error";
  if (rg.column != rf.column) d += " column";
  if (g.kind != f.kind) d += " kind";
  if (g.interface_name.data() != f.interface_name.data() || g.interface_name.size() != f.interface_name.size()) {
    d += " interface_name";
  }
  if (g.direction != f.direction) d += " direction";
  if (g.fraction_digits != f.fraction_digits) d += " fraction_digits";
  if (g.dropped_frames != f.dropped_frames || g.total_drops != f.total_drops) d += " dropcount";
  const auto& a = g.frame;
  const auto& b = f.frame;
  if (a.timestamp_ns != b.timestamp_ns) d += " timestamp";
  if (a.id != b.id) d += " id";
  if (a.extended != b.extended || a.remote != b.remote || a.error != b.error || a.fd != b.fd) d += " flags";
  if (a.fd_flags != b.fd_flags || a.len != b.len || a.len8_dlc != b.len8_dlc) d += " len";
  if (a.data != b.data) d += " data";
  return d;
}

std::string printable(std::string_view s) {
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

TEST(CandumpFastPath, EveryRav4LineTakesTheFastPathAndMatchesTheGeneralParser) {
  const auto dir = latctl::test::can_data_dir();
  if (!dir) GTEST_SKIP() << latctl::test::can_data_missing_message();
  std::ifstream in(*dir / "comma2k19_rav4" / "toyota_rav4_comma2k19.log", std::ios::binary);
  ASSERT_TRUE(in.good());
  std::string line;
  std::size_t lines = 0;
  std::size_t fast = 0;
  std::size_t mismatches = 0;
  while (std::getline(in, line)) {
    ++lines;
    cd::ParsedLine p;
    if (cd::detail::parse_line_fast(line, p)) ++fast;
    const std::string d = differences(line);
    if (!d.empty() && ++mismatches < 5) ADD_FAILURE() << "line " << lines << ":" << d << ": '" << line << "'";
    // With its newline too, as the reader may hand it over.
    if (!differences(line + "\n").empty() || !differences(line + "\r\n").empty()) ++mismatches;
  }
  EXPECT_EQ(lines, 49404U);  // SOURCES.md: 49,404 frames, one per line
  EXPECT_EQ(fast, lines);    // the log is all plain 11-bit data frames: the fast path must take them all
  EXPECT_EQ(mismatches, 0U);
}

TEST(CandumpFastPath, SingleCharacterEditsOfEveryLineFormMatchTheGeneralParser) {
  const std::vector<std::string> bases = {
      "(1533226487.584930) can0 260#08FFFB0000001884",
      "(1533226487.584930) can0 260#",
      "(1533226487.584930) can0 7FF#0a",
      "(1533226487.584930) can0 800#11",
      "(0000000012.000001) vcan10 12345678#DEADBEEF",
      "(0000000012.000001) vcan10 1FFFFFFF#00112233445566778899",
      "(0000000012.000001) vcan10 20000004#0004000000000000",
      "(0000000012.000001) vcan10 40000004#00",
      "(9223372035.999999) can0 123#11",
      "(9223372036.000000) can0 123#11",
      "(9999999999.999999) can0 123#11",
      "(1533226487.584930) abcdefghijklmno 123#1122",
      "(1533226487.584930) abcdefghijklmnop 123#1122",
      "(1533226487.584930) can0 123#1122334455667788_F",
      "(1533226487.584930) can0 123#11.22.33",
      "(1533226487.584930) can0 123#R",
      "(1533226487.584930) can0 123#R8_D",
      "(1533226487.584930) can0 123##5112233",
      "(1533226487.584930) can0 123#1122 R",
      "(1533226487.584930)  can0  123#1122  T ",
      "(1533226487.584930123) can0 123#1122",
      "(1533226487.58493) can0 123#1122",
      "(1533226487.584930) can0 12345#80:00:11223344#00",
      "(1533226487.584930) can0 123#1122\r",
      "DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)",
  };
  const std::string alphabet = std::string("0189afAFgG#.R_rT ()\t\r\n:/") + '\0' + "\x7f\xff";
  std::size_t checked = 0;
  std::size_t fast_taken = 0;
  std::size_t mismatches = 0;
  const auto check = [&](const std::string& line) {
    ++checked;
    cd::ParsedLine p;
    if (cd::detail::parse_line_fast(line, p)) ++fast_taken;
    const std::string d = differences(line);
    if (!d.empty() && ++mismatches < 10) ADD_FAILURE() << d << ": '" << printable(line) << "'";
  };
  for (const std::string& base : bases) {
    check(base);
    check(base + "\n");
    check(base + "\r\n");
    for (std::size_t i = 0; i <= base.size(); ++i) {
      if (i < base.size()) check(base.substr(0, i) + base.substr(i + 1));  // deleted
      if (i < base.size()) check(base.substr(0, i));                       // cut
      for (char c : alphabet) {
        std::string ins = base;
        ins.insert(i, 1, c);
        check(ins);
        if (i < base.size()) {
          std::string rep = base;
          rep[i] = c;
          check(rep);
        }
      }
    }
  }
  EXPECT_EQ(mismatches, 0U) << "of " << checked << " lines";
  // Guards the test itself: a fast path that never fires would pass the comparison trivially.
  EXPECT_GT(fast_taken, 1000U);
  EXPECT_LT(fast_taken, checked / 2);
}

TEST(CandumpFastPath, FastPathDeclinesWhatTheGeneralParserRejects) {
  // By hand: each of these is a bad line (see candump_line_test.cpp); the fast path must leave it alone.
  for (const char* line : {"(9223372036.000000) can0 123#11", "(1533226487.584930) can0 800#11",
                           "(1533226487.584930) can0 123#112", "(1533226487.584930) can0 123#112233445566778899",
                           "(1533226487.584930) abcdefghijklmnop 123#11", "(1533226487.584930) can0 40000004#00",
                           "(1533226487.584930) ca/n0 123#11", "(1533226487.584930) can0 123#1G"}) {
    cd::ParsedLine p;
    EXPECT_FALSE(cd::detail::parse_line_fast(line, p)) << line;
    EXPECT_FALSE(cd::parse_line(line, p).ok()) << line;
  }
}

TEST(CandumpFastPath, ClassicLineFormatterWritesWhatPrintfWrites) {
  // The reference is can-utils' own format ("(%010lu.%06lu) %*s %03X#%02X..."), built here with snprintf.
  const auto reference = [](const latctl::hal::CanFrame& f, const char* name, const cd::FormatOptions& o) {
    char buf[256];
    const auto sec = static_cast<unsigned long long>(f.timestamp_ns / 1'000'000'000);
    const auto usec = static_cast<unsigned long long>((f.timestamp_ns % 1'000'000'000) / 1000);
    int n =
        std::snprintf(buf, sizeof buf, "(%010llu.%06llu) %*s ", sec, usec, static_cast<int>(o.interface_width), name);
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), f.extended ? "%08X#" : "%03X#", f.id);
    for (std::size_t b = 0; b < f.len; ++b) {
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", f.data[b]);
    }
    std::string s(buf, static_cast<std::size_t>(n));
    if (o.direction == cd::Direction::kReceived) s += " R";
    if (o.direction == cd::Direction::kSent) s += " T";
    return s + "\n";
  };
  std::size_t checked = 0;
  std::uint32_t seed = 12345;
  const auto next = [&] {
    seed = seed * 1664525U + 1013904223U;
    return seed >> 8;
  };
  for (const std::int64_t t : {0LL, 1LL, 999LL, 999'999'999LL, 1'533'226'487'584'930'123LL, 9'000'000'000'000'000'000LL,
                               9'223'372'035'000'000'000LL}) {
    for (int k = 0; k < 40; ++k) {
      latctl::hal::CanFrame f;
      f.timestamp_ns = t + (k == 0 ? 0 : static_cast<std::int64_t>(next()));
      f.extended = (k % 3) == 0;
      f.id = f.extended ? next() & 0x1FFFFFFFU : next() & 0x7FFU;
      f.len = static_cast<std::uint8_t>(k % 9);
      for (std::size_t b = 0; b < 8; ++b) f.data[b] = static_cast<std::uint8_t>(next());
      for (const char* name : {"can0", "v", "abcdefghijklmno"}) {
        cd::FormatOptions o;
        o.interface_width = static_cast<std::size_t>(k % 17);
        o.direction = static_cast<cd::Direction>(k % 3);
        std::array<char, cd::kMaxFormattedLine> buf{};
        const std::size_t n = cd::format_line(f, name, buf, o);
        ++checked;
        ASSERT_EQ(std::string(buf.data(), n), reference(f, name, o)) << "k=" << k << " t=" << f.timestamp_ns;
      }
    }
  }
  EXPECT_EQ(checked, 7U * 40U * 3U);
}

TEST(CandumpFastPath, Hex16DecodersAgreeWithTheByteTable) {
  // Every 16-character window of hex-heavy random text: the digit count and the decoded pairs of both the build's
  // decoder (SSE2 on x86-64) and the portable one must match a plain per-character decode.
  const std::string alphabet = std::string("0123456789abcdefABCDEFgG@`/:#\n\r .") + '\0' + "\x7f\x80\xc1\xff";
  std::uint32_t seed = 777;
  std::size_t checked = 0;
  for (int round = 0; round < 20000; ++round) {
    char q[16];
    for (char& c : q) {
      seed = seed * 1664525U + 1013904223U;
      const std::uint32_t r = seed >> 8;
      c = (r % 4 != 0) ? "0123456789abcdefABCDEF"[r % 22] : alphabet[(r / 4) % alphabet.size()];
    }
    std::size_t want_digits = 0;
    std::uint8_t want[8] = {};
    const auto nibble = [](char c) {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    while (want_digits < 16 && nibble(q[want_digits]) >= 0) ++want_digits;
    for (std::size_t b = 0; 2 * b + 1 < want_digits; ++b) {
      want[b] = static_cast<std::uint8_t>((nibble(q[2 * b]) << 4) | nibble(q[2 * b + 1]));
    }
    for (const bool portable : {false, true}) {
      std::uint64_t packed = 0;
      const std::size_t digits =
          portable ? cd::detail::decode_hex16_swar(q, packed) : cd::detail::decode_hex16(q, packed);
      ASSERT_EQ(digits, want_digits) << "round " << round << (portable ? " (portable)" : "");
      for (std::size_t b = 0; 2 * b + 1 < want_digits; ++b) {
        ASSERT_EQ(static_cast<std::uint8_t>(packed >> (8 * b)), want[b]) << "round " << round << " byte " << b;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 40000U);
}
