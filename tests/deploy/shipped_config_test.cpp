// The configuration the package installs in /etc/latctl starts the firmware on the gain table the build generated
// for its vehicle (laid out here as the package lays it out, with /usr/share/latctl pointing at build/share), and
// every shipped vehicle has its table.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "support/test_paths.hpp"

namespace fs = std::filesystem;
using latctl::test::run_command;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path share_dir() { return latctl::test::bin_dir().parent_path() / "share" / "latctl"; }

// etc/latctl/{latctl-fw.toml, vehicles/} as installed, the absolute /usr/share/latctl/ replaced by build/share.
fs::path installed_etc() {
  const fs::path etc = fs::temp_directory_path() / ("latctl_etc_" + std::to_string(::getpid())) / "etc" / "latctl";
  fs::remove_all(etc);
  fs::create_directories(etc / "vehicles");
  for (const auto& v : fs::directory_iterator(latctl::test::source_dir() / "firmware/config/vehicles")) {
    fs::copy_file(v.path(), etc / "vehicles" / v.path().filename());
  }
  std::string cfg = slurp(latctl::test::source_dir() / "deploy/etc/latctl-fw.toml");
  EXPECT_NE(cfg.find("\"/usr/share/latctl/"), std::string::npos) << cfg;
  std::string replacement = "\"";  // (one append at a time: GCC 12's -Wrestrict misfires on a + chain here)
  replacement.append(share_dir().string()).append("/");
  cfg = std::regex_replace(cfg, std::regex("\"/usr/share/latctl/"), replacement);
  std::ofstream(etc / "latctl-fw.toml") << cfg;
  return etc;
}

}  // namespace

TEST(ShippedConfig, StartsOnTheGeneratedTableOfItsVehicle) {
  const fs::path etc = installed_etc();
  // The real-time steps are the unit's business; here only the configuration and the table are checked.
  const auto r = run_command(latctl::test::program("latctl-fw") + " --config " + (etc / "latctl-fw.toml").string() +
                             " --bus null --duration 0.05 --rt-priority 0 --cpu -1 --no-mlock");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("vehicle 'lincoln_mkz' (" + (etc / "vehicles/lincoln_mkz.toml").string() + ")"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("gain table " + (share_dir() / "lincoln_mkz.gains.bin").string()), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("built-in"), std::string::npos) << r.output;
}

TEST(ShippedConfig, EveryShippedVehicleHasItsGeneratedTable) {
  std::size_t vehicles = 0;
  for (const auto& v : fs::directory_iterator(latctl::test::source_dir() / "firmware/config/vehicles")) {
    if (v.path().extension() != ".toml") continue;
    ++vehicles;
    const std::string name = v.path().stem().string();
    const fs::path table = share_dir() / (name + ".gains.bin");
    ASSERT_TRUE(fs::exists(table)) << table;
    // The table the firmware loads gives the same gains as solving the vehicle file now.
    const std::string speeds = " --speed 2,10,25,40";
    const auto from_table =
        run_command(latctl::test::program("latctl") + " gains --table " + table.string() + speeds, false);
    const auto solved =
        run_command(latctl::test::program("latctl") + " gains --vehicle " + v.path().string() + speeds, false);
    EXPECT_EQ(from_table.exit_code, 0) << from_table.output;
    EXPECT_EQ(solved.exit_code, 0) << solved.output;
    EXPECT_FALSE(from_table.output.empty());
    EXPECT_EQ(from_table.output, solved.output) << name;
  }
  EXPECT_GE(vehicles, 2u);
}
