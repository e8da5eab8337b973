// What a run leaves behind: DIR/summary.json (the metrics of docs/sim.md plus run statistics) and DIR/trace.csv.
#pragma once

#include <string>

#include "latctl/config/json_writer.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/sim/sim_run.hpp"

namespace latctl::sim {

// A writer in the layout of every simulator file (summary.json, suite.json, campaign.json, the HIL summary):
// indented, numbers in %.10g (ten significant digits: the metrics are compared by people and plotted).
[[nodiscard]] config::JsonWriter summary_writer();

// The "metrics" object: every metric of Summary under its documented name.
void write_metrics(config::JsonWriter& w, const Summary& s);

// summary.json: scenario, controller, seed, vehicle, metrics, stats.
[[nodiscard]] std::string summary_json(const RunResult& r, const std::string& vehicle_name);

// Stages DIR/trace.csv and DIR/summary.json in `staged` (DIR is created); they appear when the caller commits, so a
// run, suite or campaign that fails later leaves neither. Throws std::runtime_error naming the path.
void write_run(const std::string& dir, const RunResult& r, const std::string& vehicle_name,
               config::StagedFiles& staged);

}  // namespace latctl::sim
