// Temporary folders and files for tests, and copies of the shipped vehicle files with some values changed: one
// copy for every test binary that writes files (the gain-table tools, the firmware process, gain selection, the
// simulator's gain tables).
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/test_paths.hpp"

namespace latctl::test {

// A folder of its own for one test, TMP/latctl-SUITE.NAME-PID: emptied when made, removed with what it holds
// when the test ends.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "scratch";
    path_ = std::filesystem::temp_directory_path() / ("latctl-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] std::filesystem::path operator/(const std::string& f) const { return path_ / f; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// One folder for the whole test process, TMP/PREFIX_PID, made on first use and kept (tests of one binary share
// files in it, e.g. a gain table made once): for the binaries whose tests build on each other's files.
inline std::filesystem::path process_scratch_dir(const std::string& prefix) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  return p;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// Built with append(): GCC 12 -O3 reports a false -Wrestrict for "literal" + std::string&&.
inline std::string quote(const std::filesystem::path& p) {
  std::string q = "'";
  q.append(p.string()).append("'");
  return q;
}

// Writes to `to` a copy of the shipped vehicle file firmware/config/vehicles/SHIPPED.toml with the value of each
// `key = value` line in `values` replaced, then `extra` appended. A key that has no line of its own in the file is
// a test failure (the copy would silently keep the shipped value).
inline std::filesystem::path vehicle_copy(const std::filesystem::path& to, const std::string& shipped,
                                          const std::vector<std::pair<std::string, std::string>>& values,
                                          const std::string& extra = "") {
  std::string text = read_text(vehicle_config(shipped));
  for (const auto& [key, value] : values) {
    const std::regex line("(^|\n)" + key + " = [^\n]*");
    EXPECT_TRUE(std::regex_search(text, line)) << key << " in " << shipped;
    text = std::regex_replace(text, line, "$1" + key + " = " + value);
  }
  write_text(to, text + extra);
  return to;
}

}  // namespace latctl::test
