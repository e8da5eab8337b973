// The real `latctl dbc` binary: decoding the RAV4 trace with opendbc's _toyota_2017.dbc reproduces comma's
// independently decoded truth on every row (SOURCES.md: wheel speeds = WHEEL_SPEEDS / 3.6, steering angle =
// STEER_ANGLE + STEER_FRACTION, latest frame with t_frame <= t + 10 us, speed = mean of the wheel speeds);
// info counts; bad input gives exit code 2 and a message naming the file and line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using latctl::test::run_command;

std::string latctl_bin() { return latctl::test::program("latctl"); }

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("latctl_dbc_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

// "1533226487.589503" -> microseconds, exactly.
std::int64_t micros(const std::string& t) {
  const auto dot = t.find('.');
  std::string frac = t.substr(dot + 1);
  frac.resize(6, '0');
  return std::stoll(t.substr(0, dot)) * 1000000 + std::stoll(frac);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string f;
  while (std::getline(s, f, ',')) out.push_back(f);
  return out;
}

struct Series {
  std::vector<std::int64_t> t;
  std::vector<double> v;
  // Latest sample with time <= at (SOURCES.md's matching rule, with its 10 us allowance added by the caller).
  [[nodiscard]] double at_or_before(std::int64_t at) const {
    const auto it = std::upper_bound(t.begin(), t.end(), at);
    EXPECT_NE(it, t.begin()) << "no sample before " << at;
    if (it == t.begin()) return 0.0;
    return v[static_cast<std::size_t>(it - t.begin()) - 1];
  }
};

#define REQUIRE_DATA()                                \
  const auto data_dir = latctl::test::can_data_dir(); \
  if (!data_dir) GTEST_SKIP() << latctl::test::can_data_missing_message();

TEST(DbcDecodeCli, ACsvThatIsTheLogIsRefusedAndTheLogKept) {
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / ("latctl_dbc_same_" + std::to_string(::getpid()) + ".log");
  {
    std::ofstream f(log);
    f << "(1.000000) can0 100#0000000000000000\n";
  }
  const auto r =
      run_command(latctl_bin() + " dbc decode --dbc " + (latctl::test::source_dir() / "dbc/latctl.dbc").string() +
                  " --log " + log.string() + " --csv " + log.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--csv " + log.string() + " is the same file as --log"), std::string::npos) << r.output;
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "(1.000000) can0 100#0000000000000000");
  std::filesystem::remove(log);
}

TEST(DbcDecodeCli, Rav4TraceReproducesTheTruthOnEveryRow) {
  REQUIRE_DATA();
  const fs::path csv = temp_path("rav4.csv");
  const auto r = run_command(latctl_bin() + " dbc decode --dbc '" + (*data_dir / "opendbc/_toyota_2017.dbc").string() +
                             "' --log '" + (*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log").string() +
                             "' --csv '" + csv.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::map<std::string, Series> series;  // "MESSAGE.SIGNAL"
  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t,message,signal,value");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    ASSERT_EQ(f.size(), 4U) << line;
    ++rows;
    if (f[1] != "WHEEL_SPEEDS" && f[1] != "STEER_ANGLE_SENSOR") continue;
    auto& s = series[f[1] + "." + f[2]];
    s.t.push_back(micros(f[0]));
    s.v.push_back(std::stod(f[3]));
  }
  EXPECT_GT(rows, 0U);
  for (const char* k :
       {"WHEEL_SPEEDS.WHEEL_SPEED_FL", "WHEEL_SPEEDS.WHEEL_SPEED_FR", "WHEEL_SPEEDS.WHEEL_SPEED_RL",
        "WHEEL_SPEEDS.WHEEL_SPEED_RR", "STEER_ANGLE_SENSOR.STEER_ANGLE", "STEER_ANGLE_SENSOR.STEER_FRACTION"}) {
    ASSERT_FALSE(series[k].t.empty()) << k;
    ASSERT_TRUE(std::is_sorted(series[k].t.begin(), series[k].t.end())) << k;
  }

  std::ifstream truth(*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19_truth.csv");
  ASSERT_TRUE(std::getline(truth, line));
  EXPECT_EQ(
      line,
      "t,speed_mps,steering_angle_deg,wheel_speed_fl_mps,wheel_speed_fr_mps,wheel_speed_rl_mps,wheel_speed_rr_mps");
  std::size_t checked = 0;
  while (std::getline(truth, line)) {
    const auto f = split(line);
    ASSERT_EQ(f.size(), 7U);
    const std::int64_t t = micros(f[0]) + 10;
    const double fl = series["WHEEL_SPEEDS.WHEEL_SPEED_FL"].at_or_before(t) / 3.6;
    const double fr = series["WHEEL_SPEEDS.WHEEL_SPEED_FR"].at_or_before(t) / 3.6;
    const double rl = series["WHEEL_SPEEDS.WHEEL_SPEED_RL"].at_or_before(t) / 3.6;
    const double rr = series["WHEEL_SPEEDS.WHEEL_SPEED_RR"].at_or_before(t) / 3.6;
    const double steer = series["STEER_ANGLE_SENSOR.STEER_ANGLE"].at_or_before(t) +
                         series["STEER_ANGLE_SENSOR.STEER_FRACTION"].at_or_before(t);
    EXPECT_NEAR(fl, std::stod(f[3]), 1e-9) << "row " << checked << " t " << f[0];
    EXPECT_NEAR(fr, std::stod(f[4]), 1e-9) << "row " << checked;
    EXPECT_NEAR(rl, std::stod(f[5]), 1e-9) << "row " << checked;
    EXPECT_NEAR(rr, std::stod(f[6]), 1e-9) << "row " << checked;
    EXPECT_NEAR(steer, std::stod(f[2]), 1e-9) << "row " << checked;
    EXPECT_NEAR((fl + fr + rl + rr) / 4.0, std::stod(f[1]), 1e-9) << "row " << checked;
    ++checked;
  }
  EXPECT_EQ(checked, 2487U);  // SOURCES.md: 2,487 rows
}

TEST(DbcDecodeCli, SignalsFilterKeepsOnlyTheNamedSignals) {
  REQUIRE_DATA();
  const fs::path csv = temp_path("filtered.csv");
  const auto r = run_command(latctl_bin() + " dbc decode --dbc '" + (*data_dir / "opendbc/_toyota_2017.dbc").string() +
                             "' --log '" + (*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log").string() +
                             "' --signals WHEEL_SPEEDS.WHEEL_SPEED_FL,STEER_ANGLE_SENSOR.STEER_ANGLE --csv '" +
                             csv.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> count;
  while (std::getline(in, line)) {
    const auto f = split(line);
    ++count[f[1] + "." + f[2]];
  }
  ASSERT_EQ(count.size(), 2U);
  // grep -c ' can0 0AA#' / ' can0 025#' in the log: every frame of those ids gives one row.
  std::ifstream log(*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log");
  std::size_t n_aa = 0, n_25 = 0;
  while (std::getline(log, line)) {
    n_aa += line.find(" 0AA#") != std::string::npos ? 1U : 0U;
    n_25 += line.find(" 025#") != std::string::npos ? 1U : 0U;
  }
  EXPECT_EQ(count["WHEEL_SPEEDS.WHEEL_SPEED_FL"], n_aa);
  EXPECT_EQ(count["STEER_ANGLE_SENSOR.STEER_ANGLE"], n_25);
}

// The RAV4 log carries the radar bus too: can1 frames 0x228 (6 bytes) and 0x230 (8 bytes), 600 each (awk over
// the log), collide with _toyota_2017.dbc's 4-byte VSC1S29 and 7-byte BRAKE_2. --interface can0 leaves them out.
TEST(DbcDecodeCli, InterfaceFilterLeavesOutTheOtherBus) {
  REQUIRE_DATA();
  const std::string base = latctl_bin() + " dbc decode --dbc '" + (*data_dir / "opendbc/_toyota_2017.dbc").string() +
                           "' --log '" + (*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log").string() +
                           "' --csv '" + temp_path("if.csv").string() + "'";
  auto r = run_command(base);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(" 1200 with a length other than the DBC's"), std::string::npos) << r.output;
  r = run_command(base + " --interface can0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("49404 frames, 22500 on other interfaces,"), std::string::npos) << r.output;  // SOURCES.md
  EXPECT_NE(r.output.find(" 0 with a length other than the DBC's"), std::string::npos) << r.output;
}

TEST(DbcDecodeCli, BadInputsExitTwoNamingTheProblem) {
  REQUIRE_DATA();
  const std::string dbc = (*data_dir / "opendbc/_toyota_2017.dbc").string();
  const std::string log = (*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log").string();
  const fs::path out = temp_path("x.csv");
  auto r = run_command(latctl_bin() + " dbc decode --dbc '" + dbc + "' --log '" + log +
                       "' --signals WHEEL_SPEEDS.NOPE --csv '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("message WHEEL_SPEEDS has no signal 'NOPE'"), std::string::npos) << r.output;

  const fs::path bad_dbc = temp_path("bad.dbc");
  std::ofstream(bad_dbc) << "VERSION \"\"\nBO_ 1 X: 8 N\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" N\n SG_ B : 0|99@1+\n";
  r = run_command(latctl_bin() + " dbc decode --dbc '" + bad_dbc.string() + "' --log '" + log + "' --csv '" +
                  out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(bad_dbc.string() + ":4:12: signal length 99 out of range"), std::string::npos) << r.output;

  const fs::path bad_log = temp_path("bad.log");
  std::ofstream(bad_log) << "(1.000000) can0 0AA#0011\n(1.000001) can0 0AA#00G1\n";
  r = run_command(latctl_bin() + " dbc decode --dbc '" + dbc + "' --log '" + bad_log.string() + "' --csv '" +
                  out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(bad_log.string() + ":2"), std::string::npos) << r.output;

  r = run_command(latctl_bin() + " dbc info /nonexistent.dbc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent.dbc"), std::string::npos) << r.output;
}

TEST(DbcInfoCli, CountsOfARealFile) {
  REQUIRE_DATA();
  const auto r =
      run_command(latctl_bin() + " dbc info '" + (*data_dir / "opendbc/vw_mqbevo.dbc").string() + "'", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // SOURCES.md: 136 msgs, 16 CAN FD; 12 extended by flag + 10 large ids without it (grep), 22 mux signals.
  EXPECT_NE(r.output.find("messages: 136 (extended 22, CAN FD 16,"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("multiplexing 22,"), std::string::npos) << r.output;
  const auto v = run_command(
      latctl_bin() + " dbc info --verbose '" + (latctl::test::source_dir() / "dbc/latctl.dbc").string() + "'", false);
  ASSERT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("BO_ 0x200 STEERING_COMMAND 4 bytes, 10 ms, from LATCTL, E2E"), std::string::npos)
      << v.output;
  EXPECT_NE(v.output.find("SG_ STEER_ANGLE_CMD : 16|16@1- (0.1,0) [-800|800] \"deg\""), std::string::npos) << v.output;
}

// Several --dbc files: the RAV4 log's two buses, each decoded with its own matrix (IFACE=FILE), give exactly the
// rows of the two single-file runs restricted to their interface; given without the binding, the files' shared
// ids are a clash, and the message names both files: the first is 0x226 (grep '^BO_ 550 ': BRAKE_MODULE at line
// 646 of the powertrain matrix, TRACK_B_6 at line 223 of the radar one).
TEST(DbcDecodeCli, SeveralDbcFilesOneBusEach) {
  REQUIRE_DATA();
  const std::string pt = (*data_dir / "opendbc/toyota_tnga_k_pt_generated.dbc").string();
  const std::string radar = (*data_dir / "opendbc/toyota_adas.dbc").string();
  const std::string log = (*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log").string();
  auto rows_of = [&](const std::string& args, const std::string& name) {
    const fs::path csv = temp_path(name);
    const auto r =
        run_command(latctl_bin() + " dbc decode " + args + " --log '" + log + "' --csv '" + csv.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(csv);
    std::vector<std::string> rows;
    std::string line;
    while (std::getline(in, line)) rows.push_back(line);
    return rows;
  };
  const auto both = rows_of("--dbc 'can0=" + pt + "' --dbc 'can1=" + radar + "'", "both.csv");
  const auto only_pt = rows_of("--dbc '" + pt + "' --interface can0", "pt.csv");
  const auto only_radar = rows_of("--dbc '" + radar + "' --interface can1", "radar.csv");
  ASSERT_GT(only_pt.size(), 1U);
  ASSERT_GT(only_radar.size(), 1U);
  // The log is in time order, so the merged output is the two single runs interleaved by time; compare as sets.
  std::multiset<std::string> expected(only_pt.begin() + 1, only_pt.end());
  expected.insert(only_radar.begin() + 1, only_radar.end());
  EXPECT_EQ(std::multiset<std::string>(both.begin() + 1, both.end()), expected);

  const auto clash = run_command(latctl_bin() + " dbc decode --dbc '" + pt + "' --dbc '" + radar + "' --log '" + log +
                                 "' --csv '" + temp_path("clash.csv").string() + "'");
  EXPECT_EQ(clash.exit_code, 2);
  EXPECT_NE(clash.output.find("id 0x226 is message 'BRAKE_MODULE' in " + pt + " (line 646) and 'TRACK_B_6' in " +
                              radar + " (line 223)"),
            std::string::npos)
      << clash.output;
}

// --labels prints the VAL_ label of the raw value. The expected label comes from the VAL_ line of the file,
// read here with a regular expression (grep -n '^VAL_ 956 GEAR' / '^VAL_ 610 LKA_STATE'), applied to the numbers
// of a run without --labels: the two runs must agree row for row.
TEST(DbcDecodeCli, LabelsComeFromTheValueTables) {
  REQUIRE_DATA();
  const std::string pt = (*data_dir / "opendbc/toyota_tnga_k_pt_generated.dbc").string();
  const std::string log = (*data_dir / "comma2k19_rav4/toyota_rav4_comma2k19.log").string();
  std::map<std::string, std::map<std::string, std::string>> tables;  // signal -> number -> label
  {
    std::ifstream in(pt);
    std::string line;
    const std::regex head(R"(^VAL_ (956 GEAR|610 LKA_STATE) (.*);\s*$)");
    const std::regex pair(R"((-?\d+) \"([^\"]*)\")");
    std::smatch m;
    while (std::getline(in, line)) {
      if (!std::regex_match(line, m, head)) continue;
      const std::string name = m[1].str().substr(4);
      const std::string body = m[2].str();
      for (auto it = std::sregex_iterator(body.begin(), body.end(), pair); it != std::sregex_iterator(); ++it) {
        tables[name][(*it)[1].str()] = (*it)[2].str();
      }
    }
  }
  ASSERT_EQ(tables["GEAR"].size(), 5U);
  ASSERT_EQ(tables["LKA_STATE"].size(), 4U);
  auto run = [&](const std::string& extra, const std::string& name) {
    const fs::path csv = temp_path(name);
    const auto r =
        run_command(latctl_bin() + " dbc decode --dbc '" + pt + "' --interface can0 --log '" + log +
                    "' --signals GEAR_PACKET.GEAR,EPS_STATUS.LKA_STATE" + extra + " --csv '" + csv.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(csv);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) rows.push_back(split(line));
    return rows;
  };
  const auto numbers = run("", "numbers.csv");
  const auto labels = run(" --labels", "labels.csv");
  ASSERT_EQ(numbers.size(), labels.size());
  ASSERT_GT(numbers.size(), 100U);
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    ASSERT_EQ(numbers[i].size(), 4U);
    ASSERT_EQ(labels[i].size(), 4U);
    EXPECT_EQ(labels[i][0], numbers[i][0]);
    const auto& table = tables[numbers[i][2]];
    const auto it = table.find(numbers[i][3]);
    const std::string expected = it == table.end() ? numbers[i][3] : it->second;
    labelled += it == table.end() ? 0U : 1U;
    EXPECT_EQ(labels[i][3], expected) << "row " << i;
  }
  EXPECT_GT(labelled, 0U);
}

// Files cantools loads but that break the DBC grammar are read with a warning naming file:line, and refused
// under --strict: the last VAL_ without its ';' (as in opendbc's gm_global_a_powertrain.dbc) and a lone 'm'
// multiplexer marker (as in vw_pq.dbc); Tesla's two [1|0] ranges likewise.
TEST(DbcInfoCli, StrictRefusesWhatOnlyDrawsAWarningOtherwise) {
  REQUIRE_DATA();
  const fs::path gm = temp_path("gm_like.dbc");
  std::ofstream(gm) << "BU_: N\nBO_ 100 X: 8 N\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" N\nVAL_ 100 A 0 \"off\" 1 \"on\"\n";
  const fs::path vw = temp_path("vw_like.dbc");
  std::ofstream(vw) << "BU_: N\nBO_ 100 X: 8 N\n SG_ A m : 0|8@1+ (1,0) [0|0] \"\" N\n";
  const std::string tesla = (*data_dir / "opendbc/tesla_can.dbc").string();
  for (const auto& [file, where] :
       {std::pair<std::string, std::string>{gm.string(), ":5:1: "}, {vw.string(), ":3:8: "}, {tesla, ":494:48: "}}) {
    SCOPED_TRACE(file);
    auto r = run_command(latctl_bin() + " dbc info '" + file + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(file + where + "warning: "), std::string::npos) << r.output;
    r = run_command(latctl_bin() + " dbc info --strict '" + file + "'");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(file + where), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("(refused: strict)"), std::string::npos) << r.output;
  }
}

}  // namespace
