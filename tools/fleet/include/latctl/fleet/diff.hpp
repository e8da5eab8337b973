// `latctl replay-diff BASE_DIR NEW_DIR`: what changed between two corpus replays (two firmware builds or two
// configurations on the same corpus), per trace: the first frame and cycle whose output differs, the number of
// differing frames, the mode sequence of each side where it differs (decoded from LATCTL_STATUS), the largest
// steering-angle difference (STEERING_COMMAND) and where, the request bit, and the summary counters that differ.
//
// The verdict, per trace: by default any difference at all (a byte of the output log, the summary, a trace present
// on one side only, a trace that fails on one side or fails differently) is a regression. With an angle tolerance,
// frames may differ where only the commanded angle moved by at most the tolerance (their counter and checksum
// follow, and the limit_active bit, which follows the angle); still a regression: another frame count or id
// sequence, a mode, request or other fault-bit difference, an
// angle beyond the tolerance, a differing byte in a frame that is not latctl's STEERING_COMMAND/LATCTL_STATUS, a
// change in how the inputs were taken (frames_in, frames_accepted, frames_rejected, rejected_by_class), or a
// trace's presence or status.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace latctl::fleet {

struct DiffOptions {
  std::optional<double> angle_tolerance_deg;  // none: byte-identical required
};

struct DiffResult {
  std::size_t traces = 0;       // in either folder
  std::size_t differing = 0;    // any difference
  std::size_t regressions = 0;  // beyond the tolerance
  std::string json;
  std::string markdown;
};

// Throws config::ConfigError naming the folder or file for unreadable folders, summaries or logs.
[[nodiscard]] DiffResult diff_runs(const std::string& base_dir, const std::string& new_dir, const DiffOptions& o);

}  // namespace latctl::fleet
