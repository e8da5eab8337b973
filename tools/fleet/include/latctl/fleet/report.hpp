// `latctl replay-report DIR...`: the per-trace summaries (ID.summary.json) of one or more corpus-replay folders
// merged into one report, as JSON and as Markdown: totals, frames and rejections by class, time in each mode, the
// fault bits seen, final modes, the limit guard's interventions, failures, per tag and per trace. The traces are
// taken in the order of their ids and every sum is formed in that order, so the report is byte-identical however
// the corpus was split into shards and in whatever order the folders are named.
//
// Fields a summary may lack (an older or newer firmware's): the TX guard's interventions (replay.tx_guard.
// interventions) are summed where present and reported as null when no summary has them; any other counter that
// is absent counts 0. A summary that is not JSON, has no valid id, or an id another folder has too is an error.
#pragma once

#include <string>
#include <vector>

namespace latctl::fleet {

struct Report {
  std::string json;
  std::string markdown;
  std::size_t traces = 0;
  std::size_t failed = 0;
};

// Throws config::ConfigError naming the folder or file (and the key) for a folder that is not one or holds no
// summary, a summary that cannot be read, and an id present twice. With a manifest (non-empty path), the summaries
// must be exactly its traces: a trace without a summary (a task that died) or a summary of a trace it does not
// list is an error naming them.
[[nodiscard]] Report build_report(const std::vector<std::string>& dirs, const std::string& manifest = {});

}  // namespace latctl::fleet
