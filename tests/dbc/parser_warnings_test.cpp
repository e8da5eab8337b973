// What the parser accepts with a warning: each case is a small DBC text with one defect, the warning's position
// worked out by hand, and the same text refused under ParseOptions::strict (a DbcError at that position).
// Overlap cases take their bit layouts from the DBC rules (Intel: start bit is the LSB and bits count up;
// Motorola: start bit is the MSB and bits count down within a byte, then continue at bit 7 of the next byte).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "latctl/dbc/parser.hpp"

namespace latctl::dbc {
namespace {

const std::string kBo = "BU_: N\nBO_ 100 X: 8 N\n";

std::string sig(const std::string& name, const std::string& layout, const std::string& range = "[0|0]") {
  return " SG_ " + name + " : " + layout + " (1,0) " + range + " \"\" N\n";
}

struct Case {
  const char* name;
  std::string text;
  std::size_t line;
  std::size_t column;
  std::string message_part;
};

std::string strict_error(const std::string& text) {
  try {
    static_cast<void>(parse_dbc(text, "t.dbc", ParseOptions{true}));
  } catch (const DbcError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ParserWarnings, EachDefectIsOneWarningAtItsPositionAndRefusedWhenStrict) {
  const Case cases[] = {
      {"overlapping Intel signals", kBo + sig("A", "0|8@1+") + sig("B", "4|8@1+"), 4, 1,
       "signal 'B' overlaps signal 'A' (line 3) in message 'X'"},
      // Motorola A: MSB 7 down to bit 0 of byte 0, then bits 15..12 of byte 1; Intel B: bits 12..16.
      {"overlapping Motorola signals", kBo + sig("A", "7|12@0+") + sig("B", "12|5@1+"), 4, 1,
       "signal 'B' overlaps signal 'A'"},
      {"overlap with the multiplexer",
       kBo + " SG_ S M : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ A m1 : 7|8@1+ (1,0) [0|0] \"\" N\n", 4, 1,
       "signal 'A' overlaps signal 'S'"},
      {"same multiplexer value",
       kBo + " SG_ S M : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" N\n"
             " SG_ B m1 : 12|8@1+ (1,0) [0|0] \"\" N\n",
       5, 1, "signal 'B' overlaps signal 'A'"},
      {"duplicate message name", kBo + "BO_ 101 X: 8 N\n", 3, 9,
       "message name 'X' is used again (first by id 100 at line 2)"},
      {"min above max", kBo + sig("A", "0|8@1+", "[10|5]"), 3, 23, "signal 'A' has [min|max] with min > max"},
      {"no receiver", kBo + " SG_ A : 0|8@1+ (1,0) [0|0] \"\"\n", 3, 29, "signal 'A' names no receiver"},
      {"stray token after the receivers", kBo + " SG_ A : 0|8@1+ (1,0) [0|0] \"\" N junk 5\n", 3, 34,
       "stray 'junk' after the receivers of signal 'A'"},
      {"file cut on a signal line", kBo + " SG_ A : 0|8@1+ (1,0) [0|0] \"\" N", 3, 2,
       "the file ends on the line of signal 'A' without a line break"},
      {"message without transmitter", "BO_ 100 X: 8\n", 1, 12, "message 'X' names no transmitter"},
      // vw_pq.dbc (opendbc) has a lone 'm' where a multiplexer value belongs; cantools loads it.
      {"lone m marker", kBo + " SG_ A m : 0|8@1+ (1,0) [0|0] \"\" N\n", 3, 8,
       "signal 'A' has a multiplexer marker 'm' without a value"},
      // gm_global_a_powertrain.dbc (opendbc) ends with a VAL_ that lacks its ';'; cantools loads it.
      {"VAL_ without ';' at the end", kBo + sig("A", "0|8@1+") + "VAL_ 100 A 0 \"off\" 1 \"on\"\n", 5, 1,
       "value list has no closing ';' at the end of the file"},
      {"VAL_ without ';' before a statement", kBo + sig("A", "0|8@1+") + "VAL_ 100 A 0 \"off\"\nCM_ \"x\";\n", 5, 1,
       "value list has no closing ';' before 'CM_'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    Database db;
    ASSERT_NO_THROW(db = parse_dbc(c.text, "t.dbc"));
    ASSERT_EQ(db.warnings.size(), 1U);
    EXPECT_EQ(db.warnings[0].line, c.line);
    EXPECT_EQ(db.warnings[0].column, c.column);
    EXPECT_NE(db.warnings[0].message.find(c.message_part), std::string::npos) << db.warnings[0].message;
    const std::string strict = strict_error(c.text);
    EXPECT_EQ(strict.rfind("t.dbc:" + std::to_string(c.line) + ":" + std::to_string(c.column) + ": ", 0), 0U) << strict;
    EXPECT_NE(strict.find(c.message_part), std::string::npos) << strict;
  }
}

TEST(ParserWarnings, CleanLayoutsDrawNoWarning) {
  const std::string cases[] = {
      // Adjacent Intel fields: bits 0..7 and 8..15.
      kBo + sig("A", "0|8@1+") + sig("B", "8|8@1+"),
      // Motorola A = bits 7..0 then 15..12; B = bits 11..8: adjacent, not overlapping.
      kBo + sig("A", "7|12@0+") + sig("B", "11|4@0+"),
      // Different values of one multiplexer may share bits.
      kBo +
          " SG_ S M : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" N\n"
          " SG_ B m2 : 8|16@1+ (1,0) [0|0] \"\" N\n",
      // Extended multiplexing: disjoint ranges one level up make a cascade exclusive.
      kBo +
          " SG_ S M : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ T m1M : 8|8@1+ (1,0) [0|0] \"\" N\n"
          " SG_ A m5 : 16|8@1+ (1,0) [0|0] \"\" N\n SG_ B m2 : 16|8@1+ (1,0) [0|0] \"\" N\n"
          "SG_MUL_VAL_ 100 T S 1-1;\nSG_MUL_VAL_ 100 A T 5-5;\nSG_MUL_VAL_ 100 B S 2-3;\n",
      // [0|0] and [5|5] are the DBC's "no range", not min > max; several comma-separated receivers.
      "BU_: N M\nBO_ 100 X: 8 N\n SG_ A : 0|8@1+ (1,0) [5|5] \"\" N,M\n",
      // A final line break is not needed after a statement that has its own end.
      kBo + sig("A", "0|8@1+") + "CM_ \"x\";",
  };
  for (const auto& text : cases) {
    SCOPED_TRACE(text);
    Database db;
    ASSERT_NO_THROW(db = parse_dbc(text, "t.dbc", ParseOptions{true}));
    EXPECT_TRUE(db.warnings.empty());
  }
}

TEST(ParserWarnings, WarnedFilesStillDecodeWhatTheyDefine) {
  // The lone 'm' signal is an ordinary signal; the VAL_ without ';' still lands on its signal.
  const Database db = parse_dbc(kBo + " SG_ A m : 0|8@1+ (1,0) [0|0] \"\" N\nVAL_ 100 A 0 \"off\" 1 \"on\"\n", "t.dbc");
  const Message* m = db.find_message(100, false);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->signals.size(), 1U);
  EXPECT_FALSE(m->signals[0].is_multiplexer);
  EXPECT_FALSE(m->signals[0].mux_value.has_value());
  ASSERT_EQ(m->signals[0].values.size(), 2U);
  EXPECT_EQ(m->signals[0].values[1].label, "on");
  EXPECT_EQ(db.warnings.size(), 2U);
}

TEST(ParserWarnings, AnIdentifierOnTheNextLineIsNotAReceiver) {
  // Before, "garbage" on its own line was swallowed as a second receiver of A.
  try {
    static_cast<void>(parse_dbc(kBo + sig("A", "0|8@1+") + "garbage\n", "t.dbc"));
    FAIL() << "accepted";
  } catch (const DbcError& e) {
    EXPECT_STREQ(e.what(), "t.dbc:4:1: unknown statement 'garbage'");
  }
}

}  // namespace
}  // namespace latctl::dbc
