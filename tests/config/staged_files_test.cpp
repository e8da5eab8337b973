// config::StagedFiles (the stage-and-rename facility every output goes through) and config::printable.
#include "latctl/config/staged_files.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "latctl/config/printable.hpp"
#include "latctl/config/toml_section.hpp"

namespace latctl::config {
namespace {

namespace fs = std::filesystem;

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("latctl_staged_" + std::to_string(::getpid()));
  Scratch() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(StagedFiles, NothingReachesATargetWithoutCommitAndNoTemporaryStays) {
  Scratch s;
  std::ofstream(s.dir / "a.txt") << "old";
  {
    StagedFiles staged;
    staged.stage_text((s.dir / "a.txt").string(), "new a");
    staged.stage_text((s.dir / "b.txt").string(), "new b");
    EXPECT_EQ(entries(s.dir), 3U);  // a.txt and the two temporaries
    EXPECT_EQ(slurp(s.dir / "a.txt"), "old");
  }  // destroyed uncommitted, as when an exception unwinds a failed run
  EXPECT_EQ(slurp(s.dir / "a.txt"), "old");
  EXPECT_FALSE(fs::exists(s.dir / "b.txt"));
  EXPECT_EQ(entries(s.dir), 1U);
}

TEST(StagedFiles, CommitRenamesEveryFileAndLeavesOnlyTheTargets) {
  Scratch s;
  std::ofstream(s.dir / "a.txt") << "old";
  StagedFiles staged;
  const std::string temp = staged.stage((s.dir / "a.txt").string(), "--out");
  EXPECT_EQ(fs::path(temp).parent_path(), s.dir);  // beside the target: the same file system, an atomic rename
  EXPECT_EQ(fs::path(temp).filename().string().rfind("a.txt.tmp." + std::to_string(::getpid()) + ".", 0), 0U) << temp;
  std::ofstream(temp) << "streamed";
  staged.stage_text((s.dir / "b.txt").string(), "text b");
  staged.commit();
  EXPECT_EQ(slurp(s.dir / "a.txt"), "streamed");
  EXPECT_EQ(slurp(s.dir / "b.txt"), "text b");
  EXPECT_EQ(entries(s.dir), 2U);
  EXPECT_EQ(staged.stage("-"), "-");  // stdout is never staged
  EXPECT_EQ(staged.stage(""), "");
}

TEST(StagedFiles, AFolderOrAMissingFolderIsRefusedNamingTheOption) {
  Scratch s;
  fs::create_directories(s.dir / "d");
  StagedFiles staged;
  try {
    (void)staged.stage((s.dir / "d").string(), "--csv");
    FAIL() << "a folder was staged";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--csv " + (s.dir / "d").string() + ": is a directory");
  }
  EXPECT_THROW((void)staged.stage((s.dir / "no/such/x.csv").string(), "--csv"), ConfigError);
}

// A target that is not a regular file (a device, a FIFO) is written directly: a rename onto it would replace the
// node (`--out /dev/null` as root made /dev/null a regular file). Only the path is asked for /dev/null here; the FIFO
// goes through a commit and is still a FIFO after it.
TEST(StagedFiles, ADeviceOrAFifoIsWrittenDirectlyNeverReplaced) {
  Scratch s;
  StagedFiles staged;
  EXPECT_EQ(staged.stage("/dev/null", "--out"), "/dev/null");
  const fs::path fifo = s.dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(staged.stage(fifo.string(), "--out"), fifo.string());
  staged.commit();
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(entries(s.dir), 1U);  // no temporary beside it
}

// A symbolic link as the target: the file it names gets the new bytes, and the link stays a link.
TEST(StagedFiles, ALinkIsKeptAndTheFileItNamesReplaced) {
  Scratch s;
  write_file_atomically((s.dir / "real.txt").string(), "old");
  fs::create_symlink(s.dir / "real.txt", s.dir / "link.txt");
  write_file_atomically((s.dir / "link.txt").string(), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(s.dir / "link.txt")));
  EXPECT_EQ(slurp(s.dir / "real.txt"), "new");
  EXPECT_EQ(entries(s.dir), 2U);
}

TEST(StagedFiles, KeepUnchangedDoesNotRewriteAnIdenticalFile) {
  Scratch s;
  const fs::path p = s.dir / "h.hpp";
  write_file_atomically(p.string(), "same");
  const auto stamp = fs::last_write_time(p);
  fs::last_write_time(p, stamp - std::chrono::hours(1));  // an old time stamp a rewrite would replace
  write_file_atomically(p.string(), "same", true);
  EXPECT_EQ(fs::last_write_time(p), stamp - std::chrono::hours(1));
  write_file_atomically(p.string(), "different", true);
  EXPECT_EQ(slurp(p), "different");
}

TEST(Printable, EscapesControlCharactersAndNothingElse) {
  EXPECT_EQ(printable("car\x1b[2J\a"), "car\\x1b[2J\\x07");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("del\x7f"), "del\\x7f");
  EXPECT_EQ(printable("csi \xc2\x9b"
                      "31m"),
            "csi \\xc2\\x9b31m");  // U+009B, the 8-bit CSI, in UTF-8
  EXPECT_EQ(printable("Stra\xc3\x9f"
                      "e \xc2\xb0"),
            "Stra\xc3\x9f"
            "e \xc2\xb0");  // other UTF-8 unchanged
  EXPECT_EQ(printable("two\nlines\t"), "two\\x0alines\\x09");
  EXPECT_EQ(printable("two\nlines\t", true), "two\nlines\t");
}

}  // namespace
}  // namespace latctl::config
