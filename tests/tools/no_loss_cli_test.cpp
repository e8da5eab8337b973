// Every command as a user runs it, against the outputs it must not damage: a run that fails part-way leaves each
// output path absent or holding its old bytes (and no temporary behind); an output that is an input is refused
// (exit 2, the input keeps every byte, the message names both options and the path); a folder given as an input
// file is "is a directory" naming the option or key; a Riccati failure names the vehicle file, the speed and what
// failed; control characters from a file's text reach the terminal escaped.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "lqr_test_util.hpp"
#include "support/test_paths.hpp"

namespace latctl::test {
namespace {

namespace fs = std::filesystem;

std::string latctl() { return program("latctl"); }
std::string latctl_fw() { return program("latctl-fw"); }
std::string mkz() { return quote(vehicle_config("lincoln_mkz")); }
std::string fw_toml() { return quote(source_dir() / "firmware/config/latctl-fw.toml"); }
std::string dbc() { return quote(source_dir() / "dbc/latctl.dbc"); }

// A candump log whose third line is corrupt, after two good ones (the replay has already written cycles).
void write_log_bad_at_line_3(const fs::path& p) {
  write_text(p, "(1.000000) can0 7F0#00\n(1.010000) can0 100#0011223344556677\n(1.020000) can0 7F0#0\n");
}

// No staged temporary (`NAME.tmp.PID.N`) is left anywhere under `dir`.
void expect_no_temporaries(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

constexpr const char* kOld = "old bytes of an earlier run\n";

TEST(NoLoss, AFailedReplayLeavesNoOutputAndKeepsOldOnes) {
  ScratchDir d;
  write_log_bad_at_line_3(d / "in.log");
  write_text(d / "old.log", kOld);
  const std::string base = latctl() + " replay --config " + fw_toml() + " --in " + quote(d / "in.log");
  const auto r = run_command(base + " --out " + quote(d / "o.log") + " --summary " + quote(d / "s.json") +
                             " --inputs-csv " + quote(d / "i.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("in.log:3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "o.log"));
  EXPECT_FALSE(fs::exists(d / "s.json"));
  EXPECT_FALSE(fs::exists(d / "i.csv"));
  const auto again = run_command(base + " --out " + quote(d / "old.log"));
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_EQ(read_text(d / "old.log"), kOld);
  expect_no_temporaries(d.path());
}

TEST(NoLoss, AFailedDbcDecodeKeepsTheOldCsv) {
  ScratchDir d;
  write_log_bad_at_line_3(d / "in.log");
  write_text(d / "o.csv", kOld);
  const auto r = run_command(latctl() + " dbc decode --dbc " + dbc() + " --log " + quote(d / "in.log") + " --csv " +
                             quote(d / "o.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(read_text(d / "o.csv"), kOld);
  expect_no_temporaries(d.path());
}

TEST(NoLoss, ASimWhoseSecondOutputCannotBeWrittenWritesNeither) {
  ScratchDir d;
  fs::create_directories(d / "run");
  write_text(d / "run/trace.csv", kOld);
  fs::create_directories(d / "a_folder");
  const auto r = run_command(latctl() + " sim --scenario offset_left_20mps --out " + quote(d / "run") + " --can-log " +
                             quote(d / "a_folder"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--can-log " + (d / "a_folder").string() + ": is a directory"), std::string::npos)
      << r.output;
  EXPECT_EQ(read_text(d / "run/trace.csv"), kOld);
  EXPECT_FALSE(fs::exists(d / "run/summary.json"));
  expect_no_temporaries(d.path());
}

TEST(NoLoss, APlantWhoseSummaryCannotBeWrittenLeavesNoTrace) {
  ScratchDir d;
  fs::create_directories(d / "run/summary.json");  // a folder where the summary goes: the rename must fail
  const auto r = run_command(latctl() + " plant --vehicle " + mkz() +
                             " --scenario offset_left_20mps --bus null --duration 0.1 --wait-controller 0 --out " +
                             quote(d / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("summary.json: is a directory"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "run/trace.csv"));
  expect_no_temporaries(d.path());
}

TEST(NoLoss, AGaingenWhoseSecondOutputCannotBeWrittenKeepsTheFirst) {
  ScratchDir d;
  write_text(d / "g.csv", kOld);
  fs::create_directories(d / "a_folder");
  const auto r = run_command(latctl() + " gaingen --vehicle " + mkz() + " --csv " + quote(d / "g.csv") + " --table " +
                             quote(d / "a_folder"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(read_text(d / "g.csv"), kOld);
  expect_no_temporaries(d.path());
}

// ---- an output that is an input ----

struct SameFileCase {
  std::string name;
  std::string command;  // {D} is the scratch folder
  std::string input;    // relative to D: the file that must keep its bytes
  std::string expect;   // in the message ({D} replaced)
};

TEST(NoLoss, AnOutputThatIsAnInputIsRefusedInEveryCommand) {
  ScratchDir d;
  const std::string D = d.path().string();
  const std::string vehicle = read_text(vehicle_config("lincoln_mkz"));
  const std::vector<SameFileCase> cases{
      {"gaingen --csv", latctl() + " gaingen --vehicle {D}/v.toml --csv {D}/v.toml", "v.toml",
       "--csv {D}/v.toml is the same file as --vehicle {D}/v.toml"},
      {"gaingen --table via a link", latctl() + " gaingen --vehicle {D}/v.toml --table {D}/link.toml", "v.toml",
       "--table {D}/link.toml is the same file as --vehicle {D}/v.toml"},
      {"sim --can-log",
       latctl() + " sim --vehicle {D}/v.toml --scenario offset_left_20mps --out {D}/o --can-log {D}/v.toml", "v.toml",
       "--can-log {D}/v.toml is the same file as --vehicle {D}/v.toml"},
      {"sim --out holds the vehicle",
       latctl() + " sim --vehicle {D}/o2/summary.json --scenario offset_left_20mps --out {D}/o2", "o2/summary.json",
       "--out {D}/o2 would overwrite --vehicle {D}/o2/summary.json"},
      {"sim --suite --out holds the vehicle in a run folder",
       latctl() + " sim --suite --vehicle {D}/o3/s_curve_30mps/lqr/trace.csv --out {D}/o3",
       "o3/s_curve_30mps/lqr/trace.csv", "--out {D}/o3 would overwrite --vehicle {D}/o3/s_curve_30mps/lqr/trace.csv"},
      {"plant --out holds the vehicle",
       latctl() + " plant --vehicle {D}/o4/trace.csv --scenario offset_left_20mps --bus null --duration 0.1 "
                  "--wait-controller 0 --out {D}/o4",
       "o4/trace.csv", "--out {D}/o4 would overwrite --vehicle {D}/o4/trace.csv"},
      {"latctl-fw --tx-log", latctl_fw() + " --config {D}/fw.toml --bus null --duration 0.05 --tx-log {D}/v.toml",
       "v.toml", "--tx-log {D}/v.toml is the same file as [firmware] vehicle {D}/v.toml"},
      {"latctl-fw --stats-json",
       latctl_fw() + " --config {D}/fw.toml --bus null --duration 0.05 --stats-json {D}/fw.toml", "fw.toml",
       "--stats-json {D}/fw.toml is the same file as --config {D}/fw.toml"},
  };
  const auto expand = [&](std::string s) {
    for (std::size_t p = s.find("{D}"); p != std::string::npos; p = s.find("{D}")) s.replace(p, 3, D);
    return s;
  };
  for (const SameFileCase& c : cases) {
    fs::remove_all(d.path());
    for (const char* sub : {"o", "o2", "o3/s_curve_30mps/lqr", "o4"}) fs::create_directories(d / sub);
    write_text(d / "v.toml", vehicle);
    fs::create_symlink(d / "v.toml", d / "link.toml");
    write_text(d / "fw.toml", "[firmware]\nvehicle = \"" + (d / "v.toml").string() + "\"\n");
    if (!fs::exists(d / c.input)) write_text(d / c.input, vehicle);
    const std::string before = read_text(d / c.input);
    const auto r = run_command(expand(c.command));
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(expand(c.expect)), std::string::npos) << c.name << ": " << r.output;
    EXPECT_EQ(read_text(d / c.input), before) << c.name;
  }
}

// ---- a folder given as a file ----

struct DirectoryCase {
  std::string name;
  std::string command;  // {D}: an existing folder
  std::string expect;   // the option or key and the path, then ": is a directory"
};

TEST(NoLoss, AFolderGivenAsAnInputFileIsSaidToBeOne) {
  ScratchDir d;
  const std::string D = (d / "folder").string();
  fs::create_directories(D);
  write_log_bad_at_line_3(d / "in.log");
  const std::string log = quote(d / "in.log");
  write_text(d / "fw_vehicle.toml", "[firmware]\nvehicle = \"" + D + "\"\n");
  write_text(d / "fw_table.toml",
             "[firmware]\nvehicle = \"" + vehicle_config("lincoln_mkz").string() + "\"\ngain_table = \"" + D + "\"\n");
  const std::string out = " --out " + quote(d / "o");
  const std::vector<DirectoryCase> cases{
      {"replay --config", latctl() + " replay --config {D} --in " + log + out, "--config {D}: is a directory"},
      {"replay --in", latctl() + " replay --config " + fw_toml() + " --in {D}" + out, "--in {D}: is a directory"},
      {"replay [firmware] vehicle",
       latctl() + " replay --config " + quote(d / "fw_vehicle.toml") + " --in " + log + out,
       "[firmware] vehicle = {D}: is a directory"},
      {"replay [firmware] gain_table",
       latctl() + " replay --config " + quote(d / "fw_table.toml") + " --in " + log + out,
       "[firmware] gain_table = {D}: is a directory"},
      {"replay --manifest", latctl() + " replay --manifest {D} --out-dir " + quote(d / "o"),
       "--manifest {D}: is a directory"},
      {"dbc decode --dbc", latctl() + " dbc decode --dbc {D} --log " + log + " --csv -", "--dbc {D}: is a directory"},
      {"dbc decode --log", latctl() + " dbc decode --dbc " + dbc() + " --log {D} --csv -", "--log {D}: is a directory"},
      {"dbc info", latctl() + " dbc info {D}", "FILE {D}: is a directory"},
      {"dbc codegen --dbc", latctl() + " dbc codegen --dbc {D} --out " + quote(d / "o.hpp"),
       "--dbc {D}: is a directory"},
      {"gaingen --vehicle", latctl() + " gaingen --vehicle {D} --csv " + quote(d / "g.csv"),
       "--vehicle {D}: is a directory"},
      {"gains --vehicle", latctl() + " gains --vehicle {D} --speed 10", "--vehicle {D}: is a directory"},
      {"gains --table", latctl() + " gains --table {D} --speed 10", "--table {D}: is a directory"},
      {"sim --vehicle", latctl() + " sim --vehicle {D} --scenario offset_left_20mps" + out,
       "--vehicle {D}: is a directory"},
      {"sim --scenario", latctl() + " sim --scenario {D}" + out, "--scenario {D}: is a directory"},
      {"sim --gain-table", latctl() + " sim --gain-table {D} --scenario offset_left_20mps" + out,
       "--gain-table {D}: is a directory"},
      {"plant --vehicle", latctl() + " plant --vehicle {D} --scenario offset_left_20mps --bus null" + out,
       "--vehicle {D}: is a directory"},
      {"plant --scenario", latctl() + " plant --vehicle " + mkz() + " --scenario {D} --bus null" + out,
       "--scenario {D}: is a directory"},
      {"plant --gain-table",
       latctl() + " plant --vehicle " + mkz() + " --gain-table {D} --scenario offset_left_20mps --bus null" + out,
       "--gain-table {D}: is a directory"},
      {"replay-report --manifest", latctl() + " replay-report " + quote(d.path()) + " --manifest {D}",
       "--manifest {D}: is a directory"},
      {"latctl-fw --config", latctl_fw() + " --config {D} --bus null --duration 0.05", "--config {D}: is a directory"},
      {"latctl-fw [firmware] vehicle",
       latctl_fw() + " --config " + quote(d / "fw_vehicle.toml") + " --bus null --duration 0.05",
       "[firmware] vehicle = {D}: is a directory"},
  };
  // A scenario NAME is not a path: a folder of that name in the working directory (as a run's own output folder
  // is) does not shadow the shipped scenario.
  fs::create_directories(d / "cwd" / "offset_left_20mps");
  const auto named = run_command("cd " + quote(d / "cwd") + " && " + latctl() +
                                 " sim --scenario offset_left_20mps --out " + quote(d / "cwd" / "o"));
  EXPECT_EQ(named.exit_code, 0) << named.output;
  for (const DirectoryCase& c : cases) {
    std::string cmd = c.command;
    std::string expect = c.expect;
    for (std::size_t p = cmd.find("{D}"); p != std::string::npos; p = cmd.find("{D}")) cmd.replace(p, 3, D);
    for (std::size_t p = expect.find("{D}"); p != std::string::npos; p = expect.find("{D}")) expect.replace(p, 3, D);
    const auto r = run_command(cmd);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << c.name << ": " << r.output;
  }
}

// ---- the Riccati solve fails for a vehicle ----

// Q = 1e8 on every state against R = 1e-6: within each key's range, but 14 orders of magnitude apart the doubling
// algorithm's residual stays at 1e-5 (the bar is 1e-10) at the first grid speed, 1 m/s.
TEST(NoLoss, ARiccatiFailureNamesTheFileTheSpeedAndTheKeys) {
  ScratchDir d;
  std::string v = read_text(vehicle_config("lincoln_mkz"));
  const auto set = [&v](const std::string& key, const std::string& value) {
    const std::size_t at = v.find("\n" + key + " = ");
    ASSERT_NE(at, std::string::npos) << key;
    v.replace(at + 1, v.find('\n', at + 1) - at - 1, key + " = " + value);
  };
  set("q", "[1e8, 1e8, 1e8, 1e8]");
  set("r", "1e-6");
  write_text(d / "stiff.toml", v);
  const std::string file = (d / "stiff.toml").string();
  for (const std::string& cmd :
       {latctl() + " gaingen --vehicle " + quote(file) + " --csv " + quote(d / "g.csv"),
        latctl() + " sim --vehicle " + quote(file) + " --scenario offset_left_20mps --out " + quote(d / "o")}) {
    const auto r = run_command(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find(file + ": LQR at speed 1 m/s"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("DARE: residual"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("lqr.q and lqr.r: max(q)/R(v) = 1e+14"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "g.csv"));
  EXPECT_FALSE(fs::exists(d / "o/trace.csv"));
}

// ---- control characters ----

TEST(NoLoss, ControlCharactersFromAFileAreEscapedOnTheTerminal) {
  ScratchDir d;
  std::string v = read_text(vehicle_config("lincoln_mkz"));
  const std::size_t at = v.find("name = \"lincoln_mkz\"");
  ASSERT_NE(at, std::string::npos);
  v.replace(at, 20, "name = \"car\\u001b[2J\\u0007\"");
  write_text(d / "esc.toml", v);
  const auto r = run_command(latctl() + " gaingen --vehicle " + quote(d / "esc.toml") + " --csv " + quote(d / "g.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("car\\x1b[2J\\x07"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x07'), std::string::npos) << r.output;

  // A DBC whose unit string and value label hold ESC: `dbc info` lists them, `dbc decode` writes them to the CSV.
  write_text(d / "esc.dbc",
             "VERSION \"\"\n\nBU_: A\n\nBO_ 256 M: 1 A\n SG_ S : 0|8@1+ (1,0) [0|255] \"u\x1b[31m\" A\n\n"
             "VAL_ 256 S 1 \"on\x1b]0;pwn\x07\" ;\n");
  write_text(d / "one.log", "(1.000000) can0 100#01\n");
  const auto info = run_command(latctl() + " dbc info --verbose " + quote(d / "esc.dbc"));
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("u\\x1b[31m"), std::string::npos) << info.output;
  EXPECT_EQ(info.output.find('\x1b'), std::string::npos) << info.output;
  const auto dec = run_command(latctl() + " dbc decode --labels --dbc " + quote(d / "esc.dbc") + " --log " +
                               quote(d / "one.log") + " --csv " + quote(d / "o.csv"));
  EXPECT_EQ(dec.exit_code, 0) << dec.output;
  const std::string csv = read_text(d / "o.csv");
  EXPECT_NE(csv.find("on\\x1b]0;pwn\\x07"), std::string::npos) << csv;
  EXPECT_EQ(csv.find('\x1b'), std::string::npos) << csv;
}

}  // namespace
}  // namespace latctl::test
