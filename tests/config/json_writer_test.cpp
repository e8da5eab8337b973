// The one JSON writer: both layouts, both number formats, RFC 8259 escaping, null for non-finite numbers. The
// expected texts are typed from the formats' definitions (and printf's and RFC 8259's rules), not taken from the
// writer: the reports that use it are compared byte for byte.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "latctl/config/json_writer.hpp"

namespace latctl::config {
namespace {

using Layout = JsonWriter::Layout;
using Numbers = JsonWriter::Numbers;

void write_sample(JsonWriter& w) {
  w.begin_object();
  w.key("name").value("lane");
  w.key("list").begin_array().value(1).value(true).null().end_array();
  w.key("empty").begin_object().end_object();
  w.key("none").begin_array().end_array();
  w.key("nested").begin_object().key("x").value(std::uint64_t{2}).end_object();
  w.end_object();
}

TEST(JsonWriter, IndentedLayoutPutsEachElementOnItsOwnLine) {
  JsonWriter w(Layout::kIndented, Numbers::kTenDigits);
  write_sample(w);
  EXPECT_EQ(w.str(),
            "{\n"
            "  \"name\": \"lane\",\n"
            "  \"list\": [\n"
            "    1,\n"
            "    true,\n"
            "    null\n"
            "  ],\n"
            "  \"empty\": {},\n"
            "  \"none\": [],\n"
            "  \"nested\": {\n"
            "    \"x\": 2\n"
            "  }\n"
            "}\n");
}

TEST(JsonWriter, OneLineLayoutSeparatesWithCommaSpace) {
  JsonWriter w(Layout::kOneLine, Numbers::kShortest);
  write_sample(w);
  EXPECT_EQ(w.str(), R"({"name": "lane", "list": [1, true, null], "empty": {}, "none": [], "nested": {"x": 2}})");
}

std::string number(Numbers n, double v) {
  JsonWriter w(Layout::kOneLine, n);
  w.value(v);
  return w.str();
}

TEST(JsonWriter, ShortestNumbersReadBackExactly) {
  EXPECT_EQ(number(Numbers::kShortest, 0.1), "0.1");
  EXPECT_EQ(number(Numbers::kShortest, 0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(number(Numbers::kShortest, 1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(number(Numbers::kShortest, 2.0), "2");
  EXPECT_EQ(number(Numbers::kShortest, -1.5e-7), "-1.5e-07");
}

TEST(JsonWriter, TenDigitNumbersArePrintfG10) {
  EXPECT_EQ(number(Numbers::kTenDigits, 0.1 + 0.2), "0.3");
  EXPECT_EQ(number(Numbers::kTenDigits, 1.0 / 3.0), "0.3333333333");
  EXPECT_EQ(number(Numbers::kTenDigits, 2.0), "2");
  EXPECT_EQ(number(Numbers::kTenDigits, 12345678901.0), "1.23456789e+10");
  EXPECT_EQ(number(Numbers::kTenDigits, -1.5e-7), "-1.5e-07");
}

TEST(JsonWriter, NonFiniteNumbersAreNull) {
  for (const Numbers n : {Numbers::kShortest, Numbers::kTenDigits}) {
    EXPECT_EQ(number(n, std::numeric_limits<double>::quiet_NaN()), "null");
    EXPECT_EQ(number(n, std::numeric_limits<double>::infinity()), "null");
    EXPECT_EQ(number(n, -std::numeric_limits<double>::infinity()), "null");
  }
  JsonWriter w(Layout::kOneLine, Numbers::kShortest);
  w.begin_array().value(std::optional<double>{}).value(std::optional<double>{0.5}).end_array();
  EXPECT_EQ(w.str(), "[null, 0.5]");
}

TEST(JsonWriter, IntegersKeepEveryDigit) {
  JsonWriter w(Layout::kOneLine, Numbers::kTenDigits);
  w.begin_array();
  w.value(std::numeric_limits<std::uint64_t>::max());
  w.value(std::numeric_limits<std::int64_t>::min());
  w.value(-7);
  w.end_array();
  EXPECT_EQ(w.str(), "[18446744073709551615, -9223372036854775808, -7]");
}

TEST(JsonWriter, EscapesPerRfc8259) {
  // The two that must be escaped, the three short forms, other control characters as \u00XX (lower-case hex);
  // DEL and bytes >= 0x80 (UTF-8) pass through.
  EXPECT_EQ(JsonWriter::escape("a\"b\\c"), R"("a\"b\\c")");
  EXPECT_EQ(JsonWriter::escape("\n\r\t"), R"("\n\r\t")");
  EXPECT_EQ(JsonWriter::escape(std::string("\x00\x01\x1f\x1b", 4)), R"("\u0000\u0001\u001f\u001b")");
  EXPECT_EQ(JsonWriter::escape("\x7f\xc3\xa9/"), "\"\x7f\xc3\xa9/\"");
  JsonWriter w(Layout::kOneLine, Numbers::kShortest);
  w.begin_object().key("k\n").value("v\x02").end_object();
  EXPECT_EQ(w.str(), R"({"k\n": "v\u0002"})");
}

TEST(JsonWriter, RawValuesAreWrittenAsTheyAre) {
  JsonWriter inner(Layout::kOneLine, Numbers::kShortest);
  inner.begin_array().value(1).value(2).end_array();
  JsonWriter w(Layout::kOneLine, Numbers::kShortest);
  w.begin_object().key("a").raw(inner.str()).key("b").value(3).end_object();
  EXPECT_EQ(w.str(), R"({"a": [1, 2], "b": 3})");
}

}  // namespace
}  // namespace latctl::config
