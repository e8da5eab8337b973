// `latctl gaingen` and `latctl gains` as a user runs them: the outputs and their formats (the binary checked by an
// independent Python reader), the summary line, bad input (exit 2, message naming file/key/value, nothing
// written, existing files untouched), and `gains` returning what the firmware's lookup returns.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/crc32.hpp"
#include "latctl/lqr/lqr.hpp"
#include "lqr_test_util.hpp"
#include "support/test_paths.hpp"

namespace latctl::lqr {
namespace {

namespace fs = std::filesystem;
using test::quote;

std::string latctl() { return quote(test::bin_dir() / "latctl"); }
std::string mkz() { return quote(test::vehicle_config("lincoln_mkz")); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

std::vector<double> fields(const std::string& line) {
  std::vector<double> out;
  std::istringstream s(line);
  for (std::string t; std::getline(s, t, ',');) out.push_back(std::stod(t));
  return out;
}

TEST(GaingenCli, WritesAllFourOutputsAndASummaryLine) {
  test::ScratchDir dir;
  const auto r = test::run_command(latctl() + " gaingen --vehicle " + mkz() + " --csv " + quote(dir / "g.csv") +
                                       " --header " + quote(dir / "g.hpp") + " --table " + quote(dir / "g.bin") +
                                       " --plot " + quote(dir / "g.png"),
                                   /*merge_stderr=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto out = lines_of(r.output);
  ASSERT_EQ(out.size(), 1u) << r.output;
  for (const char* part :
       {"391 entries", "grid 1..40 m/s step 0.1", "solve ", " ms", "worst ", "iterations", "R(v) = 10*(1+(v/9)^6)"}) {
    EXPECT_NE(out[0].find(part), std::string::npos) << part << " in: " << out[0];
  }

  const auto csv = lines_of(test::read_text(dir / "g.csv"));
  ASSERT_EQ(csv.size(), 392u);
  EXPECT_EQ(csv[0], "speed_mps,k_ed,k_ed_dot,k_ephi,k_ephi_dot");
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const auto f = fields(csv[i]);
    ASSERT_EQ(f.size(), 5u) << csv[i];
    EXPECT_NEAR(f[0], 1.0 + 0.1 * static_cast<double>(i - 1), 1e-12);
  }
  EXPECT_EQ(fields(csv.back())[0], 40.0);

  // The binary, read by Python's struct + zlib, holds exactly the CSV's doubles, and the input hash Python computes
  // itself from the vehicle TOML (the documented canonical text, FNV-1a 64) with [lqr] period_s.
  const auto reader = test::source_dir() / "tests" / "tools" / "read_gain_files.py";
  const auto py = test::run_command(test::python() + " " + quote(reader) + " " + quote(dir / "g.bin") + " " +
                                    quote(dir / "g.csv") + " " + mkz());
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_EQ(py.output.rfind("OK 391 ", 0), 0u) << py.output;
  EXPECT_NE(py.output.find(" 0.01"), std::string::npos) << py.output;

  const std::string header = test::read_text(dir / "g.hpp");
  EXPECT_NE(header.find("kVehicleName = \"lincoln_mkz\""), std::string::npos);
  EXPECT_NE(header.find("kEntries = 391;"), std::string::npos);
  EXPECT_NE(header.find("kDiscretization = \"zoh\""), std::string::npos);
  // The same hash in the header and in the binary's header field.
  const std::string hash = py.output.substr(7, 16);
  EXPECT_NE(header.find("kInputHash = 0x" + hash + "ull"), std::string::npos) << hash;

  const std::string png = test::read_text(dir / "g.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // Only the targets: no temporary file left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 4);
}

TEST(GaingenCli, CsvRowsAreTheExactSolutions) {
  test::ScratchDir dir;
  ASSERT_EQ(test::run_command(latctl() + " gaingen --vehicle " + mkz() + " --csv " + quote(dir / "g.csv")).exit_code,
            0);
  const auto f = config::load_vehicle_file(test::vehicle_config("lincoln_mkz"));
  const auto csv = lines_of(test::read_text(dir / "g.csv"));
  for (std::size_t i : {std::size_t{1}, std::size_t{2}, std::size_t{100}, std::size_t{391}}) {
    const auto row = fields(csv[i]);
    const core::Gain k = solve_at_speed(f.vehicle, f.lqr, row[0]).k;
    for (int c = 0; c < 4; ++c) EXPECT_EQ(row[static_cast<std::size_t>(c) + 1], k(c)) << "row " << i;  // %.17g
  }
}

// A copy of the shipped file with one line replaced (or removed, when `with` is empty).
fs::path mutated(const test::ScratchDir& dir, const std::string& line_prefix, const std::string& with) {
  std::istringstream in(test::read_text(test::vehicle_config("lincoln_mkz")));
  std::string out;
  bool hit = false;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind(line_prefix, 0) == 0) {
      hit = true;
      if (!with.empty()) out += with + "\n";
    } else {
      out += l + "\n";
    }
  }
  EXPECT_TRUE(hit) << line_prefix;
  const fs::path p = dir / "bad.toml";
  test::write_text(p, out);
  return p;
}

TEST(GaingenCli, BadConfigExitsTwoNamesFileKeyValueAndWritesNothing) {
  struct Bad {
    std::string prefix, with, key, value;
  };
  const std::vector<Bad> cases{
      {"mass_kg", "mass_kg = -2080.0", "vehicle.mass_kg", "-2080"},
      {"r =", "r = 0.0", "lqr.r", "0"},
      {"discretization", "discretization = \"euler\"", "lqr.discretization", "\"euler\""},
      {"speed_min_mps", "speed_min_mps = 45.0", "lqr.speed_max_mps", "40"},
      {"q =", "q = [1.0, -1.0, 1.0, 1.0]", "lqr.q", "-1"},
      {"steering_ratio", "steering_ratio = 16.0\nwheel_count = 4", "vehicle.wheel_count", "4"},
      {"speed_step_mps", "speed_step_mps = 0.001", "lqr.speed_step_mps", "0.001"},  // 39001 entries > capacity
      {"yaw_inertia_kgm2", "", "vehicle.yaw_inertia_kgm2", "missing"},
  };
  for (const auto& c : cases) {
    test::ScratchDir dir;
    const fs::path bad = mutated(dir, c.prefix, c.with);
    test::write_text(dir / "old.csv", "keep me");
    const auto r = test::run_command(latctl() + " gaingen --vehicle " + quote(bad) + " --csv " +
                                     quote(dir / "old.csv") + " --table " + quote(dir / "g.bin") + " --plot " +
                                     quote(dir / "g.png") + " --header " + quote(dir / "g.hpp"));
    EXPECT_EQ(r.exit_code, 2) << c.key << ": " << r.output;
    EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.key), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.value), std::string::npos) << r.output;
    EXPECT_EQ(test::read_text(dir / "old.csv"), "keep me");
    EXPECT_FALSE(fs::exists(dir / "g.bin"));
    EXPECT_FALSE(fs::exists(dir / "g.png"));
    EXPECT_FALSE(fs::exists(dir / "g.hpp"));
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
    EXPECT_EQ(files, 2) << "only bad.toml and old.csv may exist";
  }
}

TEST(GaingenCli, MissingOutputDirectoryIsAUsageErrorAndNothingIsWritten) {
  test::ScratchDir dir;
  const auto r = test::run_command(latctl() + " gaingen --vehicle " + mkz() + " --csv " + quote(dir / "g.csv") +
                                   " --table " + quote(dir / "nowhere" / "g.bin"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "g.csv"));
}

TEST(GaingenCli, MissingVehicleFileAndMissingOptionAreUsageErrors) {
  EXPECT_EQ(test::run_command(latctl() + " gaingen --vehicle /nonexistent/x.toml").exit_code, 2);
  EXPECT_EQ(test::run_command(latctl() + " gaingen --csv out.csv").exit_code, 2);
  const auto help = test::run_command(latctl() + " gaingen --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--table"), std::string::npos);
}

TEST(GainsCli, PrintsTheTableLookupAtEachSpeed) {
  test::ScratchDir dir;
  ASSERT_EQ(test::run_command(latctl() + " gaingen --vehicle " + mkz() + " --csv " + quote(dir / "g.csv")).exit_code,
            0);
  const auto csv = lines_of(test::read_text(dir / "g.csv"));
  const auto r = test::run_command(latctl() + " gains --vehicle " + mkz() + " --speed 10,0.5,55,12.34",
                                   /*merge_stderr=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto out = lines_of(r.output);
  ASSERT_EQ(out.size(), 5u) << r.output;
  EXPECT_EQ(out[0], "speed_mps,k_ed,k_ed_dot,k_ephi,k_ephi_dot");
  // 10 m/s is grid row 91 (1 + 0.1 * 90): the stored row, digit for digit.
  EXPECT_EQ(out[1], csv[91]);
  // Below and above the grid: clamped to the end rows.
  EXPECT_EQ(out[2].substr(out[2].find(',')), csv[1].substr(csv[1].find(',')));
  EXPECT_EQ(out[3].substr(out[3].find(',')), csv[391].substr(csv[391].find(',')));
  // Off the grid: within the accuracy bar of the exact solution.
  const auto f = config::load_vehicle_file(test::vehicle_config("lincoln_mkz"));
  const auto row = fields(out[4]);
  const core::Gain k(row[1], row[2], row[3], row[4]);
  EXPECT_LE(test::relative_gain_error(k, solve_at_speed(f.vehicle, f.lqr, 12.34).k), 1e-4);
}

TEST(GainsCli, ReadsABinaryTableAndRejectsACorruptOne) {
  test::ScratchDir dir;
  ASSERT_EQ(test::run_command(latctl() + " gaingen --vehicle " + mkz() + " --table " + quote(dir / "g.bin")).exit_code,
            0);
  const auto from_file = test::run_command(latctl() + " gains --table " + quote(dir / "g.bin") + " --speed 7.77");
  const auto from_toml = test::run_command(latctl() + " gains --vehicle " + mkz() + " --speed 7.77");
  ASSERT_EQ(from_file.exit_code, 0) << from_file.output;
  EXPECT_EQ(from_file.output, from_toml.output);

  std::string bytes = test::read_text(dir / "g.bin");
  bytes[100] = static_cast<char>(bytes[100] ^ 0x01);
  test::write_text(dir / "bad.bin", bytes);
  const auto bad = test::run_command(latctl() + " gains --table " + quote(dir / "bad.bin") + " --speed 7.77");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.bin"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("CRC"), std::string::npos) << bad.output;

  test::write_text(dir / "short.bin", bytes.substr(0, 50));
  const auto trunc = test::run_command(latctl() + " gains --table " + quote(dir / "short.bin") + " --speed 7.77");
  EXPECT_EQ(trunc.exit_code, 2);
  EXPECT_NE(trunc.output.find("truncated"), std::string::npos) << trunc.output;
}

TEST(GainsCli, RejectsBadArguments) {
  for (const std::string args : {" --speed nan", " --speed -1", " --speed abc", " --speed 1,,2", ""}) {
    const auto r = test::run_command(latctl() + " gains --vehicle " + mkz() + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
  }
  const auto both = test::run_command(latctl() + " gains --vehicle " + mkz() + " --table x.bin --speed 1");
  EXPECT_EQ(both.exit_code, 2) << both.output;
  const auto neither = test::run_command(latctl() + " gains --speed 1");
  EXPECT_EQ(neither.exit_code, 2) << neither.output;
}

}  // namespace
}  // namespace latctl::lqr
