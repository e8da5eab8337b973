// `latctl replay --config FILE --in TRACE.log --out OUT.log [--summary OUT.json] [--inputs-csv IN.csv]`: the
// firmware's RX checks, controller step and TX encoding (latctl::fwcycle, the code latctl-fw runs) on a candump
// trace, on the trace's own clock; writes what the firmware would have sent, in candump -l form. Deterministic: same
// input, same bytes. `latctl replay --manifest FILE --out-dir DIR [--jobs N] [--shard I/K]` does the same for every
// trace of a corpus manifest (tools/fleet, docs/fleet.md).
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cmd_fleet.hpp"
#include "commands.hpp"
#include "latctl/app/fw_config.hpp"
#include "latctl/app/inputs_csv.hpp"
#include "latctl/app/replay.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"

namespace latctl::cli {

namespace {

struct ReplayCliOptions {
  std::string config;
  app::ReplayOptions replay;
  std::string summary;
  std::string inputs_csv;
  std::string gain_table;
  fleet::FleetCliOptions fleet;
};

int run_replay_command(ReplayCliOptions o) {
  if (!o.fleet.manifest.empty()) {
    if (!o.config.empty() || !o.replay.in.empty() || !o.replay.out.empty() || !o.summary.empty() ||
        !o.inputs_csv.empty() || !o.replay.interface_filter.empty()) {
      throw config::ConfigError(
          "--manifest: replaces --config, --in, --out, --summary, --inputs-csv and --interface (its columns)");
    }
    o.fleet.tx_interface = o.replay.tx_interface;
    o.fleet.max_gap_s = o.replay.max_gap_s;
    return fleet::run_fleet_command(o.fleet);
  }
  if (o.config.empty() || o.replay.in.empty() || o.replay.out.empty()) {
    throw config::ConfigError("--config, --in and --out are required (or --manifest and --out-dir)");
  }
  if (!o.fleet.out_dir.empty() || !o.fleet.shard.empty()) {
    throw config::ConfigError("--out-dir/--shard need --manifest");
  }
  if (o.replay.tx_interface.empty() || o.replay.tx_interface.size() > 15 ||
      o.replay.tx_interface.find_first_of(" \t\r\n()#") != std::string::npos) {
    throw config::ConfigError("--tx-interface \"" + o.replay.tx_interface + "\": must be 1..15 characters " +
                              "without spaces, '(', ')' or '#' (a candump interface name)");
  }
  config::refuse_directory("--config", o.config);
  config::refuse_directory("--in", o.replay.in);
  config::refuse_same_files({{"--config", o.config}, {"--in", o.replay.in}},
                            {{"--out", o.replay.out}, {"--summary", o.summary}, {"--inputs-csv", o.inputs_csv}});
  app::FwConfig cfg = app::load_fw_config(o.config);
  for (const std::string& w : cfg.port_warnings) std::cerr << "latctl replay: warning: " << w << "\n";
  if (!o.gain_table.empty()) {
    config::refuse_directory("--gain-table", o.gain_table);
    cfg.gain_table_path = o.gain_table;
  }
  app::ConfiguredCycle cc = app::build_cycle(cfg);
  o.replay.bus_interfaces = app::replay_bus_interfaces(cfg, cc.cycle->port(), o.replay.interface_filter);
  // Every output is staged and renamed only when the whole trace has replayed: a bad line, a gap or a write error
  // part-way leaves each output path as it was.
  config::StagedFiles staged;
  const std::string out_target = o.replay.out;
  o.replay.out = staged.stage(out_target, "--out");
  std::optional<app::InputsCsvWriter> inputs;
  if (!o.inputs_csv.empty()) {
    inputs.emplace(staged.stage(o.inputs_csv, "--inputs-csv"));
    o.replay.on_cycle = [&inputs](std::int64_t tick_ns, const app::FwCycle& fw) { inputs->row(tick_ns, fw.inputs()); };
  }
  const app::ReplaySummary s = app::run_replay(*cc.cycle, o.replay);
  if (inputs) inputs->close();
  const std::string json = app::replay_summary_json(s, *cc.cycle);
  if (!o.summary.empty()) staged.stage_text(o.summary, json + "\n", "--summary");
  staged.commit();
  const app::CycleCounters& c = cc.cycle->counters();
  std::cerr << "latctl replay: " << s.frames_in << " frames in (" << s.frames_ignored << " ignored, "
            << s.frames_rejected << " rejected), " << c.cycles << " cycles, " << s.frames_out << " frames out; "
            << c.mode_transitions << " mode transitions, final mode " << core::to_string(cc.cycle->outputs().mode)
            << "\n";
  return kExitOk;
}

}  // namespace

void add_replay_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ReplayCliOptions>();
  auto* cmd = app.add_subcommand("replay", "run the firmware cycle on a candump trace, on the trace's clock");
  cmd->add_option("--config", o->config, "firmware configuration TOML (as latctl-fw --config)");
  cmd->add_option("--in", o->replay.in, "candump log to replay ('-' = stdin)");
  cmd->add_option("--out", o->replay.out, "candump -l log of what the firmware sends ('-' = stdout)");
  cmd->add_option("--summary", o->summary, "summary JSON (cycles, frames, modes, faults)");
  cmd->add_option("--gain-table", o->gain_table,
                  "gain table file in place of [firmware] gain_table (it must match the vehicle all the same)");
  cmd->add_option("--inputs-csv", o->inputs_csv, "per-cycle inputs the firmware built (t_s, speed_mps, ...)");
  fleet::add_fleet_replay_options(*cmd, o->fleet);
  cmd->add_option("--interface", o->replay.interface_filter, "replay only frames logged on this interface");
  cmd->add_option("--tx-interface", o->replay.tx_interface, "interface name on the output lines")
      ->capture_default_str();
  cmd->add_option("--max-gap", o->replay.max_gap_s, "longest silence in the trace accepted, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->check([](const std::string& text) {
        const double v = std::strtod(text.c_str(), nullptr);
        return std::isfinite(v) ? std::string() : std::string("must be a finite number of seconds, got " + text);
      });
  cmd->callback([&ctx, o] { run_guarded(ctx, "replay", [&] { return run_replay_command(*o); }); });
}

}  // namespace latctl::cli
