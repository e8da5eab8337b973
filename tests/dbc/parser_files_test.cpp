// The parser on every real DBC in shared/data/can (opendbc/ and cantools/). Expected counts come from
// SOURCES.md where it gives them and otherwise from grep over the files (commands in the comments), never from
// the parser itself.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "latctl/dbc/frame_decoder.hpp"
#include "latctl/dbc/parser.hpp"
#include "latctl/dbc/text.hpp"
#include "support/test_paths.hpp"

namespace latctl::dbc {
namespace {

std::filesystem::path data_file(const std::string& rel) { return *test::can_data_dir() / rel; }

std::string read(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

#define REQUIRE_DATA()                                                           \
  do {                                                                           \
    if (!test::can_data_dir()) GTEST_SKIP() << test::can_data_missing_message(); \
  } while (0)

struct Expected {
  const char* file;
  std::size_t messages;         // grep -c '^BO_ '
  std::size_t signals;          // grep -c '^ *SG_ '
  std::size_t val_statements;   // grep -c '^VAL_ '
  std::size_t id_flag;          // BO_ ids >= 2^31 (awk '$2 >= 2147483648')
  std::size_t id_unflagged;     // BO_ ids in 2048 .. 2^31-1, written without the flag
  std::size_t fd;               // BO_ length > 8
  std::size_t mux_indicated;    // grep -Ec '^\s*SG_ \S+ (M|m[0-9]+M?) :'
  std::size_t signed_motorola;  // grep -c '@0-'
  std::size_t float32;          // SIG_VALTYPE_ ... : 1
  std::size_t float64;          // SIG_VALTYPE_ ... : 2
};

// SOURCES.md: tesla 44 msgs / 38 mux / 172 VAL_; vw_mqbevo 136 msgs / 16 FD / 12 extended / 22 mux;
// ESR 80 msgs / 280 signed Motorola; vehicle.dbc 217 msgs all extended / 462 SG_; _toyota_2017 50 msgs;
// toyota_tnga_k_pt_generated 57 msgs; toyota_nodsu_pt_generated 60 msgs;
// abs 18 msgs / 39 mux; msxii 73 mux. The rest by grep (tr -d '\r' first for the CRLF files).
const Expected kFiles[] = {
    {"opendbc/ESR.dbc", 80, 868, 5, 0, 0, 0, 0, 280, 0, 0},
    {"opendbc/_toyota_2017.dbc", 50, 310, 51, 0, 0, 0, 0, 23, 0, 0},
    {"opendbc/tesla_can.dbc", 44, 572, 172, 0, 0, 0, 38, 0, 0, 0},
    {"opendbc/toyota_adas.dbc", 33, 179, 2, 0, 0, 0, 0, 48, 0, 0},
    {"opendbc/toyota_nodsu_pt_generated.dbc", 60, 380, 57, 0, 0, 0, 0, 33, 0, 0},
    {"opendbc/toyota_tnga_k_pt_generated.dbc", 57, 353, 55, 0, 0, 0, 0, 30, 0, 0},
    {"opendbc/vw_mqbevo.dbc", 136, 1198, 99, 12, 10, 16, 22, 0, 0, 0},
    {"cantools/abs.dbc", 18, 89, 5, 0, 0, 0, 39, 0, 0, 0},
    {"cantools/big_numbers.dbc", 2, 2, 0, 1, 0, 0, 0, 0, 0, 0},
    {"cantools/choices.dbc", 1, 1, 1, 0, 0, 0, 0, 0, 0, 0},
    {"cantools/cp1252.dbc", 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"cantools/floating_point.dbc", 2, 3, 0, 0, 0, 0, 0, 0, 2, 1},
    {"cantools/foobar.dbc", 5, 8, 1, 4, 0, 1, 0, 2, 2, 0},
    {"cantools/issue_184_extended_mux_cascaded.dbc", 1, 5, 0, 1, 0, 0, 5, 0, 0, 0},
    {"cantools/j1939.dbc", 2, 2, 0, 2, 0, 0, 0, 0, 0, 0},
    {"cantools/motohawk.dbc", 1, 3, 1, 0, 0, 0, 0, 1, 0, 0},
    {"cantools/msxii_system_can.dbc", 1, 73, 0, 0, 0, 0, 73, 0, 0, 0},
    {"cantools/multiplex_2.dbc", 4, 19, 0, 4, 0, 0, 19, 0, 2, 0},
    {"cantools/signed.dbc", 11, 18, 0, 0, 0, 0, 0, 9, 0, 0},
    {"cantools/variable_dlc.dbc", 2, 8, 0, 2, 0, 1, 0, 0, 0, 0},
    {"cantools/vehicle.dbc", 217, 462, 15, 217, 0, 0, 0, 0, 0, 0},
};

TEST(ParserRealFiles, EveryFileParsesWithTheCountsOfItsText) {
  REQUIRE_DATA();
  std::set<std::string> covered;
  for (const auto& e : kFiles) {
    SCOPED_TRACE(e.file);
    covered.insert(e.file);
    Database db;
    ASSERT_NO_THROW(db = load_dbc_file(data_file(e.file)));
    EXPECT_EQ(db.messages.size(), e.messages);
    EXPECT_EQ(db.signal_count(), e.signals);
    std::size_t flagged = 0, extended = 0, fd = 0, mux = 0, sm = 0, f32 = 0, f64 = 0, with_values = 0;
    std::size_t unknown_value_refs = 0, unflagged_warnings = 0;
    for (const auto& m : db.messages) {
      flagged += (m.file_id & 0x80000000U) != 0 ? 1U : 0U;
      extended += m.extended ? 1U : 0U;
      fd += m.is_fd() ? 1U : 0U;
      for (const auto& s : m.signals) {
        mux += (s.is_multiplexer || s.mux_value) ? 1U : 0U;
        sm += (s.desc.layout.is_signed && s.desc.layout.order == ByteOrder::kMotorola) ? 1U : 0U;
        f32 += s.desc.layout.value_type == ValueType::kFloat32 ? 1U : 0U;
        f64 += s.desc.layout.value_type == ValueType::kFloat64 ? 1U : 0U;
        with_values += s.values.empty() ? 0U : 1U;
      }
    }
    for (const auto& w : db.warnings) {
      if (w.message.find("unknown signal") != std::string::npos) ++unknown_value_refs;
      if (w.message.find("without the extended flag") != std::string::npos) ++unflagged_warnings;
    }
    EXPECT_EQ(flagged, e.id_flag);
    EXPECT_EQ(extended, e.id_flag + e.id_unflagged);
    EXPECT_EQ(unflagged_warnings, e.id_unflagged);
    EXPECT_EQ(fd, e.fd);
    EXPECT_EQ(mux, e.mux_indicated);
    EXPECT_EQ(sm, e.signed_motorola);
    EXPECT_EQ(f32, e.float32);
    EXPECT_EQ(f64, e.float64);
    // Every VAL_ statement lands on its signal, or is reported as a dangling reference.
    EXPECT_EQ(with_values + unknown_value_refs, e.val_statements);
  }
  // No file of the shared folders is left out.
  for (const char* dir : {"opendbc", "cantools"}) {
    for (const auto& entry : std::filesystem::directory_iterator(*test::can_data_dir() / dir)) {
      if (entry.path().extension() != ".dbc") continue;
      EXPECT_EQ(covered.count(std::string(dir) + "/" + entry.path().filename().string()), 1U) << entry.path();
    }
  }
}

TEST(ParserRealFiles, TeslaHasTwoInvertedRangesAndOneDanglingValueTableReference) {
  REQUIRE_DATA();
  const Database db = load_dbc_file(data_file("opendbc/tesla_can.dbc"));
  ASSERT_EQ(db.warnings.size(), 3U);
  // sed -n 494,495p: UI_autopilotControlRequest and UI_ulcStalkConfirm are written [1|0].
  EXPECT_EQ(db.warnings[0].line, 494U);
  EXPECT_NE(db.warnings[0].message.find("'UI_autopilotControlRequest' has [min|max] with min > max"),
            std::string::npos);
  EXPECT_EQ(db.warnings[1].line, 495U);
  EXPECT_NE(db.warnings[1].message.find("'UI_ulcStalkConfirm' has [min|max] with min > max"), std::string::npos);
  EXPECT_EQ(db.warnings[2].line, 783U);  // grep -n 'UI_mapSpeedLimit' : VAL_ for a signal the message lacks
  EXPECT_NE(db.warnings[2].message.find("UI_mapSpeedLimit"), std::string::npos);
  EXPECT_THROW(static_cast<void>(load_dbc_file(data_file("opendbc/tesla_can.dbc"), ParseOptions{true})), DbcError);
}

TEST(ParserRealFiles, ToyotaPcsHudHasThreeOverlappingSignals) {
  REQUIRE_DATA();
  // _toyota_2017.dbc lines 256-263 (PCS_HUD, all Motorola): SET_ME_X10 39|8 covers bits 39..32, so PCS_DUST (34)
  // and PCS_TEMP (35) lie inside it; PCS_SENSITIVITY 55|8 covers 55..48, FRD_ADJ 53|3 covers 53..51. The two
  // generated matrices import the same file 4 lines lower.
  for (const auto& [file, shift] : {std::pair<const char*, std::size_t>{"opendbc/_toyota_2017.dbc", 0},
                                    {"opendbc/toyota_tnga_k_pt_generated.dbc", 4},
                                    {"opendbc/toyota_nodsu_pt_generated.dbc", 4}}) {
    SCOPED_TRACE(file);
    const Database db = load_dbc_file(data_file(file));
    ASSERT_EQ(db.warnings.size(), 3U);
    EXPECT_EQ(db.warnings[0].line, 260U + shift);
    EXPECT_NE(db.warnings[0].message.find("'SET_ME_X10' overlaps signal 'PCS_DUST'"), std::string::npos);
    EXPECT_EQ(db.warnings[1].line, 260U + shift);
    EXPECT_NE(db.warnings[1].message.find("'SET_ME_X10' overlaps signal 'PCS_TEMP'"), std::string::npos);
    EXPECT_EQ(db.warnings[2].line, 263U + shift);
    EXPECT_NE(db.warnings[2].message.find("'PCS_SENSITIVITY' overlaps signal 'FRD_ADJ'"), std::string::npos);
  }
}

TEST(ParserRealFiles, ToyotaSpaceBeforeColonAndMotorolaSignals) {
  REQUIRE_DATA();
  const Database db = load_dbc_file(data_file("opendbc/_toyota_2017.dbc"));
  const Message* cruise = db.find_message(869, false);
  ASSERT_NE(cruise, nullptr);  // "BO_ 869 DSU_CRUISE : 7 DSU"
  EXPECT_EQ(cruise->name, "DSU_CRUISE");
  EXPECT_EQ(cruise->length, 7);
  EXPECT_EQ(cruise->transmitter, "DSU");
  const Message* time = db.find_message(1043, false);
  ASSERT_NE(time, nullptr);
  EXPECT_EQ(time->name, "TIME");
  const Message* steer = db.find_message("STEER_ANGLE_SENSOR");
  ASSERT_NE(steer, nullptr);
  const Signal* angle = steer->find_signal("STEER_ANGLE");
  ASSERT_NE(angle, nullptr);  // SG_ STEER_ANGLE : 3|12@0- (1.5,0) [-500|500] "deg" XXX
  EXPECT_EQ(angle->desc.layout.start_bit, 3);
  EXPECT_EQ(angle->desc.layout.length, 12);
  EXPECT_EQ(angle->desc.layout.order, ByteOrder::kMotorola);
  EXPECT_TRUE(angle->desc.layout.is_signed);
  EXPECT_EQ(angle->desc.factor, 1.5);
  EXPECT_EQ(angle->desc.minimum, -500);
  EXPECT_EQ(angle->desc.maximum, 500);
  EXPECT_EQ(angle->unit, "deg");
  const Signal* fr = db.find_message("WHEEL_SPEEDS")->find_signal("WHEEL_SPEED_FR");
  ASSERT_NE(fr, nullptr);
  EXPECT_EQ(fr->receivers, (std::vector<std::string>{"AFS", "BSR", "DS1", "FCM", "KSS", "MAV", "SCS"}));
  // CM_ SG_ 37 STEER_FRACTION "1/15th of the signal STEER_ANGLE, ..."
  EXPECT_EQ(steer->find_signal("STEER_FRACTION")->comment.rfind("1/15th of the signal STEER_ANGLE", 0), 0U);
}

TEST(ParserRealFiles, ExponentFactorsAndExtendedIds) {
  REQUIRE_DATA();
  const Database tesla = load_dbc_file(data_file("opendbc/tesla_can.dbc"));
  std::size_t exp_factor = 0;
  for (const auto& m : tesla.messages) {
    for (const auto& s : m.signals) exp_factor += (s.desc.factor == 2e-05 || s.desc.factor == 1e-06) ? 1U : 0U;
  }
  EXPECT_GT(exp_factor, 0U);  // SOURCES.md: factors written 2E-05, 1E-06
  const Database vehicle = load_dbc_file(data_file("cantools/vehicle.dbc"));
  for (const auto& m : vehicle.messages) {
    EXPECT_TRUE(m.extended) << m.name;
    EXPECT_LE(m.id, 0x1FFFFFFFU);
  }
}

TEST(ParserRealFiles, ChoicesNegativeKeyLatin1LabelAndCrlf) {
  REQUIRE_DATA();
  const std::string text = read(data_file("cantools/choices.dbc"));
  ASSERT_NE(text.find("\r\n"), std::string::npos);
  const Database db = parse_dbc(text, "choices.dbc");
  const Signal& foo = db.messages.at(0).signals.at(0);
  ASSERT_EQ(foo.values.size(), 8U);
  EXPECT_EQ(foo.values.back().value, -5);
  EXPECT_EQ(foo.values.back().label, "A negative value");
  EXPECT_EQ(foo.values[6].label, "With space");
  EXPECT_EQ(foo.values[5].label, "#%=*\xE4'");               // the file's Latin-1 byte, kept as is
  EXPECT_EQ(to_utf8(foo.values[5].label), "#%=*\xC3\xA4'");  // and shown as UTF-8 'ä'
  ASSERT_EQ(db.value_tables.size(), 1U);
  EXPECT_EQ(db.value_tables[0].name, "Bar");
  // The same file with LF line endings and no final newline gives the same model.
  std::string lf;
  for (char c : text) {
    if (c != '\r') lf.push_back(c);
  }
  while (!lf.empty() && lf.back() == '\n') lf.pop_back();
  const Database db2 = parse_dbc(lf, "choices-lf.dbc");
  ASSERT_EQ(db2.messages.at(0).signals.at(0).values.size(), 8U);
  EXPECT_EQ(db2.messages.at(0).signals.at(0).values[5].label, foo.values[5].label);
}

TEST(ParserRealFiles, MultiLineCommentsEscapesAndAttributes) {
  REQUIRE_DATA();
  const Database abs = load_dbc_file(data_file("cantools/abs.dbc"));
  const Signal* q = nullptr;
  for (const auto& m : abs.messages) {
    if (m.id == 834) q = m.find_signal("WheelQuality_FL");
  }
  ASSERT_NE(q, nullptr);
  // CM_ SG_ 834 WheelQuality_FL "Bit matrix\nBit0 ( 1) Signal Reduced Monitored ... Bit7 (128) Invalid Individual"
  EXPECT_EQ(q->comment.rfind("Bit matrix\nBit0 ( 1) Signal Reduced Monitored\n", 0), 0U);
  EXPECT_NE(q->comment.find("\nBit7 (128) Invalid Individual"), std::string::npos);
  EXPECT_EQ(q->comment.find('\r'), std::string::npos);
  // abs.dbc: BA_DEF_DEF_ "GenMsgCycleTime" 10 and no per-message value.
  for (const auto& m : abs.messages) EXPECT_EQ(m.cycle_time_ms, std::optional<std::uint32_t>(10)) << m.name;

  const Database foobar = load_dbc_file(data_file("cantools/foobar.dbc"));  // starts with "// A comment."
  EXPECT_EQ(foobar.version, "2.0");
  ASSERT_EQ(foobar.nodes.size(), 4U);
  EXPECT_EQ(foobar.nodes[1].comment, "fam \"1\"");          // CM_ BU_ BAR "fam \"1\"";
  const Message* fum = foobar.find_message(0x12331, true);  // 2147558193 = 0x80012331
  ASSERT_NE(fum, nullptr);
  EXPECT_EQ(fum->cycle_time_ms, std::optional<std::uint32_t>(1));  // BA_ "GenMsgCycleTime" BO_ 2147558193 1
  const Message* foo = foobar.find_message(0x12330, true);
  ASSERT_NE(foo, nullptr);
  EXPECT_EQ(foo->cycle_time_ms, std::optional<std::uint32_t>(100));  // BA_DEF_DEF_ "GenMsgCycleTime" 100
  EXPECT_EQ(foobar.find_message(0x12333, true)->length, 64);
  EXPECT_EQ(foobar.find_message(0x12332, true)->extra_transmitters, (std::vector<std::string>{"FOO", "BAR"}));

  const Database big = load_dbc_file(data_file("cantools/big_numbers.dbc"));
  bool found = false;
  for (const auto& d : big.attribute_definitions) {
    if (d.name == "TheNodeAttribute") {
      found = true;
      EXPECT_EQ(d.minimum, -9.22337203685478E+018);
      EXPECT_EQ(d.maximum, 1.84467440737096E+019);
    }
  }
  EXPECT_TRUE(found);
}

TEST(ParserRealFiles, VariableDlcIsAcceptedWithAWarning) {
  REQUIRE_DATA();
  const Database db = load_dbc_file(data_file("cantools/variable_dlc.dbc"));
  std::set<unsigned> lengths;
  for (const auto& m : db.messages) lengths.insert(m.length);
  EXPECT_EQ(lengths, (std::set<unsigned>{3, 10}));
  ASSERT_EQ(db.warnings.size(), 1U);
  EXPECT_NE(db.warnings[0].message.find("not a CAN FD payload length"), std::string::npos);
}

// multiplex_2.dbc, message "Shared" (0x8C02FEFE): S0 M 0|4; S1 m1 4|4 with SG_MUL_VAL_ S1 S0 1-1, 3-3;
// S2 m2 8|8 with SG_MUL_VAL_ S2 S0 2-5.
TEST(ParserMultiplexing, ExtendedRangesDecideWhichSignalsAFrameCarries) {
  REQUIRE_DATA();
  const Database db = load_dbc_file(data_file("cantools/multiplex_2.dbc"));
  const Message* shared = db.find_message("Shared");
  ASSERT_NE(shared, nullptr);
  const auto present = [&](std::vector<std::uint8_t> f) {
    std::set<std::string> names;
    for (std::size_t i = 0; i < shared->signals.size(); ++i) {
      if (signal_present(*shared, i, f)) names.insert(shared->signals[i].name);
    }
    return names;
  };
  EXPECT_EQ(present({0x03, 0, 0, 0, 0, 0, 0, 0}), (std::set<std::string>{"S0", "S1", "S2"}));
  EXPECT_EQ(present({0x01, 0, 0, 0, 0, 0, 0, 0}), (std::set<std::string>{"S0", "S1"}));
  EXPECT_EQ(present({0x05, 0, 0, 0, 0, 0, 0, 0}), (std::set<std::string>{"S0", "S2"}));
  EXPECT_EQ(present({0x06, 0, 0, 0, 0, 0, 0, 0}), (std::set<std::string>{"S0"}));

  // "Extended": S0 M 0|4, S1 m0M 4|4 (under S0 = 0), S2/S3 under S1 = 0, S4 under S1 = 2, S5 under S0 = 1,
  // S6 M 32|8, S7 under S6 = 1, S8 under S6 = 2.
  const Message* ext = db.find_message("Extended");
  ASSERT_NE(ext, nullptr);
  std::vector<std::uint8_t> f{0x00, 0, 0, 0, 0x01, 0, 0, 0};
  std::set<std::string> names;
  for (std::size_t i = 0; i < ext->signals.size(); ++i) {
    if (signal_present(*ext, i, f)) names.insert(ext->signals[i].name);
  }
  EXPECT_EQ(names, (std::set<std::string>{"S0", "S1", "S2", "S3", "S6", "S7"}));
  f[0] = 0x20;  // S0 = 0, S1 = 2
  names.clear();
  for (std::size_t i = 0; i < ext->signals.size(); ++i) {
    if (signal_present(*ext, i, f)) names.insert(ext->signals[i].name);
  }
  EXPECT_EQ(names, (std::set<std::string>{"S0", "S1", "S4", "S6", "S7"}));
}

// issue_184: MUX_A M 0|8; muxed_A_1 m1; muxed_A_2_MUX_B m2M 8|8; muxed_B_0 / muxed_B_1 under MUX_B = 0 / 1.
TEST(ParserMultiplexing, CascadedMultiplexersDecodeOnlyTheActiveBranch) {
  REQUIRE_DATA();
  const Database db = load_dbc_file(data_file("cantools/issue_184_extended_mux_cascaded.dbc"));
  const Message& m = db.messages.at(0);
  std::vector<SignalValue> out(m.signals.size());
  const std::vector<std::uint8_t> f{0x02, 0x01, 0x00, 0x7F, 0, 0, 0, 0};
  const std::size_t n = decode_message(m, f, out);
  std::set<std::string> names;
  for (std::size_t i = 0; i < n; ++i) names.insert(m.signals[out[i].signal_index].name);
  EXPECT_EQ(names, (std::set<std::string>{"MUX_A", "muxed_A_2_MUX_B", "muxed_B_1"}));
  for (std::size_t i = 0; i < n; ++i) {
    if (m.signals[out[i].signal_index].name == "muxed_B_1") {
      EXPECT_EQ(out[i].result.value, 127.0);
    }
  }
}

}  // namespace
}  // namespace latctl::dbc
