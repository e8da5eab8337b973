// `latctl sim --gain-table` and `latctl plant --gain-table`: a table is used only when it was made from the vehicle
// file they run with (input hash) and for its loop period; otherwise exit 2 with both hashes, both files and the
// gaingen command. A matching table file gives exactly the run of the gains solved in place. Tables are made by the
// real `latctl gaingen`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace {

fs::path dir() {
  static const fs::path d = latctl::test::process_scratch_dir("latctl_sim_gains");
  return d;
}

std::string latctl() { return (latctl::test::bin_dir() / "latctl").string(); }
std::string mkz() { return fs::path(latctl::test::vehicle_config("lincoln_mkz")).lexically_normal().string(); }

fs::path gaingen(const std::string& vehicle, const std::string& name) {
  const fs::path t = dir() / name;
  const auto r = latctl::test::run_command(latctl() + " gaingen --vehicle " + vehicle + " --table " + t.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return t;
}

void expect_refused(const latctl::test::CommandResult& r, const std::vector<std::string>& parts) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const auto& p : parts) EXPECT_NE(r.output.find(p), std::string::npos) << "'" << p << "' in: " << r.output;
}

TEST(SimGainTable, AnotherVehiclesTableIsRefused) {
  const fs::path rajamani = gaingen(latctl::test::vehicle_config("rajamani_sedan").string(), "rajamani.bin");
  const std::vector<std::string> parts{"rajamani.bin", mkz(), "input hash 0x", "does not match",
                                       "latctl gaingen --vehicle " + mkz() + " --table " + rajamani.string()};
  expect_refused(latctl::test::run_command(latctl() + " sim --vehicle " + mkz() + " --scenario offset_left_20mps" +
                                           " --gain-table " + rajamani.string() + " --out " + (dir() / "x").string()),
                 parts);
  expect_refused(latctl::test::run_command(latctl() + " plant --vehicle " + mkz() + " --scenario offset_left_20mps" +
                                           " --gain-table " + rajamani.string() + " --bus null --wait-controller 0" +
                                           " --duration 0.05 --out " + (dir() / "p").string()),
                 parts);
  EXPECT_FALSE(fs::exists(dir() / "p" / "trace.csv")) << "refused before the run";
}

TEST(SimGainTable, TheVehiclesOwnTableRunsExactlyLikeTheSolvedGains) {
  const fs::path table = gaingen(mkz(), "mkz.bin");
  const std::string run = latctl() + " sim --vehicle " + mkz() + " --scenario clothoid_r250_25mps --out ";
  const auto solved = latctl::test::run_command(run + (dir() / "solved").string());
  ASSERT_EQ(solved.exit_code, 0) << solved.output;
  const auto from_file = latctl::test::run_command(run + (dir() / "file").string() + " --gain-table " + table.string());
  ASSERT_EQ(from_file.exit_code, 0) << from_file.output;
  EXPECT_NE(from_file.output.find("gain table " + table.string()), std::string::npos) << from_file.output;
  EXPECT_EQ(latctl::test::read_text(dir() / "solved" / "trace.csv"),
            latctl::test::read_text(dir() / "file" / "trace.csv"));
  // The plant accepts it (it runs no controller: 50 ms on the null bus, not waiting for one).
  const auto plant = latctl::test::run_command(
      latctl() + " plant --vehicle " + mkz() + " --scenario clothoid_r250_25mps --gain-table " + table.string() +
      " --bus null --wait-controller 0 --duration 0.05 --out " + (dir() / "plant").string());
  EXPECT_EQ(plant.exit_code, 0) << plant.output;
  EXPECT_TRUE(fs::exists(dir() / "plant" / "trace.csv"));
}

TEST(SimGainTable, AMissingOrOldTableIsRefused) {
  const fs::path none = dir() / "none.bin";
  expect_refused(latctl::test::run_command(latctl() + " sim --scenario offset_left_20mps --gain-table " +
                                           none.string() + " --out " + (dir() / "y").string()),
                 {"none.bin", "cannot open"});
  std::string old = latctl::test::read_text(gaingen(mkz(), "for_old.bin"));
  old[8] = 1;  // the version field; the CRC does not matter, the version is checked first
  std::ofstream(dir() / "old.bin", std::ios::binary) << old;
  expect_refused(latctl::test::run_command(latctl() + " plant --vehicle " + mkz() + " --scenario offset_left_20mps" +
                                           " --gain-table " + (dir() / "old.bin").string() + " --bus null" +
                                           " --wait-controller 0 --out " + (dir() / "q").string()),
                 {"old.bin", "version 1", "latctl gaingen --vehicle " + mkz()});
}

TEST(SimGainTable, ALoopPeriodThatIsNotTheTablesIsRefused) {
  // [lqr] period_s 0.01 (the table's), [controller] nominal_period_s 0.02 (the loop's).
  const fs::path slow =
      latctl::test::vehicle_copy(dir() / "slow.toml", "lincoln_mkz", {}, "\n[controller]\nnominal_period_s = 0.02\n");
  expect_refused(latctl::test::run_command(latctl() + " sim --vehicle " + slow.string() +
                                           " --scenario offset_left_20mps --out " + (dir() / "z").string()),
                 {"slow.toml", "0.01", "0.02", "nominal_period_s", "latctl gaingen --vehicle " + slow.string()});
}

}  // namespace
