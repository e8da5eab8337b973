// The corpus manifest of `latctl replay --manifest`: which traces to replay, through which firmware configuration,
// and the selection of one shard of it (`--shard I/K`). docs/fleet.md gives the grammar; in short:
//
//   # comment                                   (a line whose first non-blank character is '#'; blank lines too)
//   id,trace,config,interface,tags              the header: column names, comma-separated, in any order
//   s001,traces/s001.log,../fw.toml,,sim;lqr    one trace per line, the same number of fields as the header
//
// Columns: `trace` (candump log) and `config` (firmware configuration TOML) are required, paths relative to the
// manifest's folder unless absolute; `id` (default: the trace's file name without .log) names the outputs and must
// be unique, of [A-Za-z0-9._-] and not starting with '.'; `interface` replays only the frames logged on that
// interface (empty: all); `tags` are ';'-separated labels of [A-Za-z0-9._-] carried into the report. Fields are
// trimmed of blanks and cannot contain a comma. Every error is a config::ConfigError "FILE:LINE: ..." naming the
// column and the bad value.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace latctl::fleet {

struct ManifestEntry {
  std::string id;
  std::string trace;        // as written in the manifest
  std::string config;       // as written in the manifest
  std::string trace_path;   // resolved against the manifest's folder
  std::string config_path;  // resolved against the manifest's folder
  std::string interface;    // empty: every interface
  std::vector<std::string> tags;
  std::size_t line = 0;  // 1-based line in the manifest
};

struct Manifest {
  std::string path;
  std::vector<ManifestEntry> entries;  // in file order
};

// Throws config::ConfigError "FILE:LINE: ..." for a malformed line, a missing column, a bad id or tag, a
// duplicate id (naming both lines), and "FILE: ..." for an unreadable file or a manifest with no trace.
[[nodiscard]] Manifest read_manifest(const std::string& path);

// `--shard I/K`: entries I, I+K, I+2K, ... (0 <= I < K), the way a Slurm array task numbered I of K picks its part.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
};
// Throws config::ConfigError naming the text for anything but two decimal integers with 0 <= I < K.
[[nodiscard]] Shard parse_shard(const std::string& text);
[[nodiscard]] std::vector<ManifestEntry> select_shard(const Manifest& m, Shard s);

// True for a valid id or tag: 1..128 characters of [A-Za-z0-9._-], not starting with '.'.
[[nodiscard]] bool valid_name(const std::string& s) noexcept;

}  // namespace latctl::fleet
