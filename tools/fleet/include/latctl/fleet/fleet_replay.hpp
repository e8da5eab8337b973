// Corpus replay (`latctl replay --manifest FILE --out-dir DIR [--jobs N] [--shard I/K]`): every selected manifest
// entry is replayed by app::run_replay through its firmware configuration (app::load_fw_config / build_cycle, the
// code `latctl replay` runs on one trace), one configured FwCycle per trace, N worker threads. Per trace, in DIR:
//
//   ID.log            what the firmware sent (candump -l), as `latctl replay --out`
//   ID.inputs.csv     the per-cycle inputs (app::InputsCsvWriter), as `latctl replay --inputs-csv`
//   ID.summary.json   {"id", "trace", "config", "interface", "tags", "status": "ok"|"failed", ["error"],
//                      ["replay": the single replay's summary JSON]}
//
// Each file is staged in DIR (config::StagedFiles) and renamed when complete, the summary last, so a summary is
// present only for a finished trace and a log or CSV only beside an "ok" summary. A failing trace (missing file,
// bad line, configuration refused, write error) gets a "failed" summary with the message; its stale log and CSV
// from an earlier run are removed; the other traces go on. The outputs depend only on the inputs: the same bytes
// for any --jobs and any sharding.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "latctl/fleet/manifest.hpp"

namespace latctl::fleet {

struct FleetOptions {
  std::string out_dir;
  unsigned jobs = 1;
  Shard shard{};
  std::string tx_interface = "can0";
  double max_gap_s = 600.0;
};

struct FleetRunStats {
  std::size_t traces = 0;  // in this shard
  std::size_t ok = 0;
  std::size_t failed = 0;
  std::uint64_t frames_in = 0;
  std::uint64_t cycles = 0;
  double trace_duration_s = 0.0;  // driving time replayed
  double wall_s = 0.0;
  std::vector<std::string> failures;  // "ID: message", in manifest order
};

// The per-trace output names in DIR.
[[nodiscard]] std::string log_name(const std::string& id);
[[nodiscard]] std::string inputs_csv_name(const std::string& id);
[[nodiscard]] std::string summary_name(const std::string& id);

// Creates out_dir if needed (ConfigError when it cannot, or jobs == 0). Per-trace failures do not throw.
[[nodiscard]] FleetRunStats run_fleet(const Manifest& manifest, const FleetOptions& options);

}  // namespace latctl::fleet
