// Outputs written whole or not at all: the one stage-and-rename facility for every file a command writes.
//
// Each output is written to a temporary beside its target, `<target>.tmp.<pid>.<n>` (same folder, so the same file
// system and an atomic rename(2)), flushed to the disk with fsync(2), and renamed onto the target only by
// commit(), after the run has succeeded. A run that fails part-way, throws, or is killed leaves every target as it
// was: absent, or holding its old bytes; the destructor removes the temporaries of an uncommitted run. It lives in
// latctl_config (beside file_checks.hpp) because every writer links it: the firmware host, the HAL-less bootstrap
// generator (gaingen, dbc codegen, params) and the full `latctl`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace latctl::config {

class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles();  // removes every temporary not committed

  // Registers `target` (named by `option` in errors, e.g. "--out") and returns the temporary path to write instead.
  // "-" (stdout) and "" (no output) are returned unchanged and never staged, and so is a target that exists and is
  // not a regular file (a device such as /dev/null, a FIFO, a socket: written directly, since a rename would
  // replace the node). A symbolic link is staged beside the file it names, which the commit replaces (the link
  // stays). Throws ConfigError when the target is a directory ("--out D: is a directory") or its folder does not
  // exist.
  [[nodiscard]] std::string stage(const std::string& target, std::string_view option = {});

  // Writes `text` to a new staged temporary of `target`; returns the temporary's path.
  std::string stage_text(const std::string& target, std::string_view text, std::string_view option = {});

  // fsyncs each temporary, renames each onto its target in staging order, then fsyncs the folders. Throws
  // std::runtime_error naming the target when any step fails (the temporaries not yet renamed are removed).
  void commit();

 private:
  struct Staged {
    std::string temp;
    std::string target;
  };
  std::vector<Staged> staged_;
};

// One file through StagedFiles. With `keep_unchanged`, a target that already holds exactly `text` is not rewritten
// (a generated header or docs page keeps its time stamp, so nothing that depends on it rebuilds).
void write_file_atomically(const std::string& path, std::string_view text, bool keep_unchanged = false,
                           std::string_view option = {});

}  // namespace latctl::config
