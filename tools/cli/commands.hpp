// Every `latctl` subcommand. The bootstrap build (latctl-bootstrap, used by CMake to generate sources) has only
// the ones that do not themselves depend on generated sources.
#pragma once

#include "command.hpp"

namespace latctl::cli {

// --- bootstrap set (no generated sources needed) ---
void add_gaingen_command(CLI::App& app, CommandContext& ctx);  // cmd_gaingen.cpp
void add_gains_command(CLI::App& app, CommandContext& ctx);    // cmd_gains.cpp
void add_dbc_command(CLI::App& app, CommandContext& ctx);      // cmd_dbc.cpp (decode only in the full set)
void add_params_command(CLI::App& app, CommandContext& ctx);   // cmd_params.cpp (params.json, docs tables)
// (commands are added here as they are implemented)

// --- full set ---
void add_replay_command(CLI::App& app, CommandContext& ctx);         // cmd_replay.cpp (firmware cycle on a trace)
void add_replay_report_command(CLI::App& app, CommandContext& ctx);  // cmd_fleet.cpp (merged corpus report)
void add_replay_diff_command(CLI::App& app, CommandContext& ctx);    // cmd_fleet.cpp (two corpus runs compared)
void add_sim_command(CLI::App& app, CommandContext& ctx);            // cmd_sim.cpp (closed-loop simulation, suite)
void add_plant_command(CLI::App& app, CommandContext& ctx);          // cmd_plant.cpp (HIL plant on a real bus)
void add_faults_command(CLI::App& app, CommandContext& ctx);         // cmd_faults.cpp (the fault campaign)
void add_port_command(CLI::App& app, CommandContext& ctx);           // cmd_port.cpp (vehicle port files)

}  // namespace latctl::cli
