// The shipped systemd units pass `systemd-analyze verify` (in a scratch root holding the units, the programs they
// start and the system's own targets), the firmware service's exposure stays in systemd-analyze's "OK" band and at
// most 2.0, and the check has teeth: a unit with a bad value does not pass.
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

// A root with the host's unit directory (sysinit.target and the rest that every unit depends on), the shipped
// units over it, and the executables they name at their installed paths.
fs::path scratch_root() {
  const fs::path root = fs::temp_directory_path() / ("latctl_units_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path units = root / "lib/systemd/system";
  fs::create_directories(units);
  for (const char* host : {"/lib/systemd/system", "/usr/lib/systemd/system"}) {
    std::error_code ec;
    if (fs::is_directory(host, ec) && !fs::is_symlink(host, ec)) {
      fs::copy(host, units,
               fs::copy_options::recursive | fs::copy_options::overwrite_existing | fs::copy_options::copy_symlinks,
               ec);
    }
  }
  for (const auto& u : fs::directory_iterator(latctl::test::source_dir() / "deploy/systemd")) {
    fs::copy_file(u.path(), units / u.path().filename(), fs::copy_options::overwrite_existing);
  }
  fs::create_directories(root / "usr/bin");
  fs::create_directories(root / "usr/libexec/latctl");
  fs::copy_file(latctl::test::bin_dir() / "latctl-fw", root / "usr/bin/latctl-fw");
  fs::copy_file(latctl::test::source_dir() / "deploy/libexec/latctl-can-up", root / "usr/libexec/latctl/latctl-can-up");
  return root;
}

// systemd-analyze logs to the journal or kmsg when stderr is not a terminal: the commands below send it to stderr.
bool have_systemd_analyze() { return run_command("command -v systemd-analyze").exit_code == 0; }

}  // namespace

TEST(Units, SystemdAnalyzeVerifyPasses) {
  ASSERT_TRUE(have_systemd_analyze())
      << "systemd-analyze not found (Debian package systemd; scripts/test.sh installs it)";
  const fs::path root = scratch_root();
  // --man=no: the man pages exist only in the package (scripts/package.sh checks them there).
  const auto r = run_command("SYSTEMD_LOG_TARGET=console systemd-analyze verify --man=no --root=" + root.string() +
                             " latctl-fw.service latctl-can@can0.service");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "") << "every warning counts";
}

TEST(Units, VerifyHasTeeth) {
  ASSERT_TRUE(have_systemd_analyze());
  const fs::path root = scratch_root();
  const fs::path unit = root / "lib/systemd/system/latctl-fw.service";
  std::string text = slurp(unit);
  text = std::regex_replace(text, std::regex("ProtectSystem=strict"), "ProtectSystem=strictly");
  std::ofstream(unit) << text;
  const auto r = run_command("SYSTEMD_LOG_TARGET=console systemd-analyze verify --man=no --root=" + root.string() +
                             " latctl-fw.service");
  EXPECT_NE(r.output.find("latctl-fw.service:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("strictly"), std::string::npos) << r.output;
}

TEST(Units, FirmwareServiceExposureIsOkAndAtMostTwo) {
  ASSERT_TRUE(have_systemd_analyze());
  const fs::path root = scratch_root();
  // --threshold is in tenths: fail above 2.0. systemd calls 1.0..4.9 "OK", 0.1..0.9 "SAFE".
  const auto r = run_command(
      "SYSTEMD_LOG_TARGET=console systemd-analyze security --offline=yes --threshold=20 --root=" + root.string() +
      " latctl-fw.service");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.output, m, std::regex(R"(Overall exposure level for latctl-fw\.service: ([0-9.]+) (\w+))")))
      << r.output;
  const double exposure = std::stod(m[1]);
  EXPECT_LE(exposure, 2.0) << r.output;
  EXPECT_TRUE(m[2] == "OK" || m[2] == "SAFE" || m[2] == "PERFECT") << m[2];
  std::cout << "latctl-fw.service exposure " << m[1] << " " << m[2] << "\n";
}
