// Malformed DBC text: each case gets a DbcError whose what() is "file:line:column: message", with the position
// worked out by hand from the snippet; truncated and mutated real files never escape as anything else.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "latctl/dbc/parser.hpp"
#include "support/test_paths.hpp"

namespace latctl::dbc {
namespace {

struct Case {
  const char* name;
  std::string text;
  std::string expected_prefix;  // "t.dbc:L:C: ..." (the start of what())
};

std::string error_of(const std::string& text) {
  try {
    static_cast<void>(parse_dbc(text, "t.dbc"));
  } catch (const DbcError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kBo = "BO_ 100 X: 8 N\n";

TEST(ParserErrors, PositionAndMessage) {
  const Case cases[] = {
      {"length too large", kBo + " SG_ A : 0|65@1+ (1,0) [0|0] \"\" N\n",
       "t.dbc:2:12: signal length 65 out of range (max 64)"},
      {"length zero", kBo + " SG_ A : 0|0@1+ (1,0) [0|0] \"\" N\n", "t.dbc:2:12: signal length 0"},
      {"unterminated string", "VERSION \"abc\n", "t.dbc:1:9: unterminated string"},
      {"unknown statement", "FOO_ 1 ;\n", "t.dbc:1:1: unknown statement 'FOO_'"},
      {"signal outside message", " SG_ A : 0|8@1+ (1,0) [0|0] \"\" N\n",
       "t.dbc:1:2: signal definition 'SG_' outside a message"},
      {"mN without M", kBo + " SG_ A m1 : 0|8@1+ (1,0) [0|0] \"\" N\n",
       "t.dbc:2:1: signal 'A' of message 'X' is multiplexed (m1) but the message has no multiplexer signal (M)"},
      {"infinite factor", kBo + " SG_ A : 0|8@1+ (1e999,0) [0|0] \"\" N\n",
       "t.dbc:2:18: number 1e999 is not a finite double"},
      {"factor zero", kBo + " SG_ A : 0|8@1+ (0,0) [0|0] \"\" N\n", "t.dbc:2:18: factor 0 of signal 'A'"},
      {"control byte", "VERSION \"\"\n\x01", "t.dbc:2:1: unexpected character byte 0x01"},
      {"truncated signal", kBo + " SG_ A : 0|8@1+ (1,", "t.dbc:2:20: expected the offset, found end of file"},
      {"byte order 2", kBo + " SG_ A : 0|8@2+ (1,0) [0|0] \"\" N\n",
       "t.dbc:2:14: byte order must be 0 (Motorola) or 1 (Intel), found number 2"},
      {"sign missing", kBo + " SG_ A : 0|8@1 (1,0) [0|0] \"\" N\n",
       "t.dbc:2:16: expected '+' (unsigned) or '-' (signed), found '('"},
      {"duplicate message", kBo + kBo, "t.dbc:2:5: duplicate message id 100 (first defined at line 1)"},
      {"duplicate signal", kBo + " SG_ A : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ A : 8|8@1+ (1,0) [0|0] \"\" N\n",
       "t.dbc:3:6: duplicate signal 'A' in message 'X' (first at line 2)"},
      {"message too long", "BO_ 1 X: 65 N\n", "t.dbc:1:10: message length 65 out of range (max 64)"},
      {"id beyond 29 bits", "BO_ 2684354560 X: 8 N\n", "t.dbc:1:5: message id 2684354560 does not fit 29 bits"},
      {"id beyond 32 bits", "BO_ 4294967296 X: 8 N\n", "t.dbc:1:5: message id 4294967296 out of range"},
      {"float on 16 bits", kBo + " SG_ A : 0|16@1+ (1,0) [0|0] \"\" N\nSIG_VALTYPE_ 100 A : 1;\n",
       "t.dbc:3:22: signal 'A' is declared IEEE float but has 16 bits (needs 32)"},
      {"SG_MUL_VAL_ on a plain signal",
       kBo + " SG_ M0 : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" N\nSG_MUL_VAL_ 100 A M0 1-1;\n",
       "t.dbc:4:19: 'M0' is used as a multiplexer but is not marked M or mNM"},
      {"multiplexer cycle",
       kBo + " SG_ A m0M : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ B m0M : 8|8@1+ (1,0) [0|0] \"\" N\n"
             "SG_MUL_VAL_ 100 A B 0-0;\nSG_MUL_VAL_ 100 B A 0-0;\n",
       "t.dbc:2:1: multiplexer chain of signal 'A' in message 'X' is a cycle or deeper than 16 levels"},
      {"empty mux range",
       kBo + " SG_ S M : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" N\n"
             "SG_MUL_VAL_ 100 A S 5-2;\n",
       "t.dbc:4:21: multiplexer range 5-2 is empty"},
      {"missing semicolon", "CM_ \"x\"", "t.dbc:1:8: expected ';', found end of file"},
      {"skipped statement unterminated", "EV_ X : 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 N",
       "t.dbc:1:1: statement 'EV_' has no closing ';'"},
      {"bad mux indicator", kBo + " SG_ A x3 : 0|8@1+ (1,0) [0|0] \"\" N\n",
       "t.dbc:2:8: expected ':' or a multiplexer indicator (M, mN, mNM) after signal 'A', found 'x3'"},
      {"number glued to a word", kBo + " SG_ A : 0|8@1+ (1,0) [0|0] \"\" 5N\n", "t.dbc:2:33: malformed number '5N'"},
      {"unknown attribute type", "BA_DEF_ BO_ \"X\" BLOB;\n",
       "t.dbc:1:17: unknown attribute type 'BLOB' (expected INT, HEX, FLOAT, STRING or ENUM)"},
      {"bad cycle time", kBo + "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 100;\nBA_ \"GenMsgCycleTime\" BO_ 100 2.5;\n",
       "t.dbc:1:1: GenMsgCycleTime of message 'X' is not a whole number of milliseconds"},
      {"E2E without checksum",
       kBo + " SG_ COUNTER : 8|4@1+ (1,0) [0|15] \"\" N\n"
             "BA_DEF_ BO_ \"LatctlE2EProfile\" ENUM \"None\",\"CRC8_SAE_J1850_COUNTER4\";\n"
             "BA_ \"LatctlE2EProfile\" BO_ 100 1;\n",
       "t.dbc:1:1: message 'X' declares CRC8_SAE_J1850_COUNTER4 but lacks a CHECKSUM or COUNTER signal"},
  };
  for (const auto& c : cases) {
    const std::string what = error_of(c.text);
    EXPECT_EQ(what.substr(0, c.expected_prefix.size()), c.expected_prefix) << c.name << "\n  got: " << what;
  }
}

// A cascade S0 <- S1 <- ... <- Sk (each multiplexed by the previous one): k links deep.
std::string cascade(int k) {
  std::string t = "BO_ 100 X: 8 N\n SG_ S0 M : 0|1@1+ (1,0) [0|0] \"\" N\n";
  for (int i = 1; i <= k; ++i) {
    t += " SG_ S" + std::to_string(i) + " m1M : " + std::to_string(i) + "|1@1+ (1,0) [0|0] \"\" N\n";
  }
  for (int i = 1; i <= k; ++i) {
    t += "SG_MUL_VAL_ 100 S" + std::to_string(i) + " S" + std::to_string(i - 1) + " 1-1;\n";
  }
  return t;
}

TEST(ParserErrors, MultiplexerCascadesAreBoundedAtSixteenLevels) {
  EXPECT_NO_THROW(static_cast<void>(parse_dbc(cascade(16), "t.dbc")));
  EXPECT_EQ(error_of(cascade(17)).rfind("t.dbc:19:1: multiplexer chain of signal 'S17'", 0), 0U)
      << error_of(cascade(17));
}

TEST(ParserErrors, VectorIndependentSignalsAreNotAFrame) {
  const Database db = parse_dbc(
      "BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
      " SG_ Lost : 0|8@1+ (1,0) [0|0] \"\" N\n"
      "CM_ SG_ 3221225472 Lost \"not in any frame\";\n",
      "t.dbc");
  EXPECT_TRUE(db.messages.empty());
  EXPECT_TRUE(db.warnings.empty());
}

TEST(ParserErrors, UnreadableFileNamesTheFile) {
  try {
    static_cast<void>(load_dbc_file("/nonexistent/dir/x.dbc"));
    FAIL() << "no error";
  } catch (const DbcError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/dir/x.dbc: cannot read", 0), 0U) << e.what();
  }
}

TEST(ParserErrors, OversizedInputIsRefusedBeforeParsing) {
  const std::string big(kMaxDbcFileBytes + 1, ' ');
  EXPECT_THROW(static_cast<void>(parse_dbc(big, "big.dbc")), DbcError);
}

TEST(ParserErrors, UnknownReferencesAreWarningsNotErrors) {
  const Database db = parse_dbc(kBo +
                                    " SG_ A : 0|8@1+ (1,0) [0|0] \"\" N\nCM_ SG_ 100 B \"x\";\nVAL_ 7 A 0 \"z\";\n"
                                    "CM_ BU_ Nobody \"y\";\n",
                                "t.dbc");
  ASSERT_EQ(db.warnings.size(), 3U);
  EXPECT_EQ(db.warnings[0].line, 3U);
  EXPECT_EQ(db.warnings[0].column, 13U);
  EXPECT_NE(db.warnings[0].message.find("unknown signal 'B'"), std::string::npos);
  EXPECT_NE(db.warnings[1].message.find("unknown message id 7"), std::string::npos);
  EXPECT_NE(db.warnings[2].message.find("unknown node 'Nobody'"), std::string::npos);
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Cut a real file at many points and corrupt bytes at random: every outcome is a Database or a DbcError.
TEST(ParserErrors, TruncatedAndMutatedRealFilesGiveDefinedAnswers) {
  const auto dir = test::can_data_dir();
  if (!dir) GTEST_SKIP() << test::can_data_missing_message();
  const std::string text = read_file(*dir / "cantools/multiplex_2.dbc");
  std::size_t parsed = 0;
  std::size_t rejected = 0;
  const auto attempt = [&](const std::string& t) {
    try {
      static_cast<void>(parse_dbc(t, "m.dbc"));
      ++parsed;
    } catch (const DbcError& e) {
      ++rejected;
      EXPECT_EQ(std::string(e.what()).rfind("m.dbc:", 0), 0U) << e.what();
    }
  };
  for (std::size_t cut = 0; cut <= text.size(); cut += 7) attempt(text.substr(0, cut));
  std::mt19937 rng(4);
  for (int i = 0; i < 3000; ++i) {
    std::string t = text;
    for (int k = 0; k < 3; ++k) t[rng() % t.size()] = static_cast<char>(rng() % 256);
    attempt(t);
  }
  EXPECT_GT(parsed, 0U);
  EXPECT_GT(rejected, 0U);
}

}  // namespace
}  // namespace latctl::dbc
