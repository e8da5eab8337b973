// The corpus commands' front ends (tools/fleet does the work): the manifest options of `latctl replay`, its
// --inputs-csv file for a single trace, `latctl replay-report` and `latctl replay-diff`.
#pragma once

#include <optional>
#include <string>

#include "command.hpp"
#include "latctl/app/inputs_csv.hpp"
#include "latctl/app/replay.hpp"

namespace latctl::fleet {

struct FleetCliOptions {
  std::string manifest;
  std::string out_dir;
  unsigned jobs = 1;
  std::string shard;  // "I/K"; empty: all
  std::string tx_interface = "can0";
  double max_gap_s = 600.0;
};

void add_fleet_replay_options(CLI::App& replay, FleetCliOptions& o);
// Exit 0 when every trace replayed, 1 when one or more failed (each recorded in its summary), 2 for bad options or
// an unreadable manifest.
[[nodiscard]] int run_fleet_command(const FleetCliOptions& o);

}  // namespace latctl::fleet
