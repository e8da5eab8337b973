// The one project version and the build's commit: both executables print project(VERSION) of the top-level
// CMakeLists.txt (read here from the file, not from the generated header) and the commit git reports for the
// source tree; cmake/version/stamp.cmake marks a dirty tree and says so outside git instead of failing.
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

std::string project_version() {
  const std::string cml = slurp(latctl::test::source_dir() / "CMakeLists.txt");
  std::smatch m;
  if (!std::regex_search(cml, m, std::regex(R"(project\(latctl VERSION ([0-9]+\.[0-9]+\.[0-9]+))"))) return "";
  return m[1];
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("latctl_version_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Runs the stamp script on `source` and returns the header it wrote.
std::string stamp(const fs::path& source, const std::string& extra = "") {
  const fs::path out = source.parent_path() / (source.filename().string() + "-version.hpp");
  const auto r = run_command(std::string(LATCTL_CMAKE_COMMAND) + " -DSOURCE_DIR=" + source.string() +
                             " -DOUT=" + out.string() + " -DVERSION=9.8.7 " + extra + " -P " +
                             (latctl::test::source_dir() / "cmake" / "version" / "stamp.cmake").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return slurp(out);
}

}  // namespace

TEST(Version, BothExecutablesPrintTheProjectVersionAndTheCommit) {
  const std::string v = project_version();
  ASSERT_FALSE(v.empty()) << "no project(latctl VERSION x.y.z) in CMakeLists.txt";
  const auto head = run_command("git -C " + latctl::test::source_dir().string() + " rev-parse --short=12 HEAD", false);
  for (const std::string prog : {"latctl", "latctl-fw"}) {
    const auto r = run_command(latctl::test::program(prog) + " --version", false);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const std::string out = trim(r.output);
    EXPECT_EQ(out.rfind(prog + " " + v + " (", 0), 0u) << out;
    if (head.exit_code == 0) {
      // The binary was built from this tree; the commit is the one checked out (perhaps marked dirty).
      EXPECT_TRUE(out == prog + " " + v + " (git " + trim(head.output) + ")" ||
                  out == prog + " " + v + " (git " + trim(head.output) + "-dirty)")
          << out << " against HEAD " << head.output;
    } else {
      EXPECT_EQ(out, prog + " " + v + " (not built from a git checkout)");
    }
  }
}

TEST(Version, StampOutsideGitSaysSoInsteadOfFailing) {
  const fs::path d = temp_dir("no_git");
  const std::string h = stamp(d);
  EXPECT_NE(h.find("kText = \"9.8.7 (not built from a git checkout)\""), std::string::npos) << h;
  EXPECT_NE(h.find("kCommit = \"unknown\""), std::string::npos) << h;
  // A packager building from a tarball names the commit.
  const std::string given = stamp(d, "-DGIT_COMMIT=abcdef123456");
  EXPECT_NE(given.find("kText = \"9.8.7 (commit abcdef123456)\""), std::string::npos) << given;
}

TEST(Version, StampNamesTheCommitAndMarksADirtyTree) {
  if (run_command("git --version").exit_code != 0) GTEST_SKIP() << "git is not installed";
  const fs::path d = temp_dir("repo");
  const std::string git = "git -C " + d.string() + " -c user.name=t -c user.email=t@example.invalid ";
  std::ofstream(d / "a.txt") << "one\n";
  ASSERT_EQ(run_command(git + "init -q && " + git + "add a.txt && " + git + "commit -q -m one").exit_code, 0);
  const std::string commit = trim(run_command(git + "rev-parse --short=12 HEAD", false).output);
  ASSERT_EQ(commit.size(), 12u);

  std::string h = stamp(d);
  EXPECT_NE(h.find("kText = \"9.8.7 (git " + commit + ")\""), std::string::npos) << h;
  EXPECT_NE(h.find("kDirty = false"), std::string::npos) << h;

  // An untracked file is not part of the commit's tree and does not make it dirty; an edited tracked file does.
  std::ofstream(d / "untracked.txt") << "x\n";
  h = stamp(d);
  EXPECT_NE(h.find("kDirty = false"), std::string::npos) << h;
  std::ofstream(d / "a.txt") << "two\n";
  h = stamp(d);
  EXPECT_NE(h.find("kText = \"9.8.7 (git " + commit + "-dirty)\""), std::string::npos) << h;
  EXPECT_NE(h.find("kCommit = \"" + commit + "-dirty\""), std::string::npos) << h;
  EXPECT_NE(h.find("kDirty = true"), std::string::npos) << h;
}
