// `latctl gaingen`: solves the exact LQR gain table of a vehicle file and writes it as CSV, a C++ header,
// a binary table and/or a plot. All outputs are produced in full (as temporary files beside their targets)
// before any is renamed into place, so a failure anywhere leaves every target path untouched.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/gain_trust.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/gain_outputs.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::cli {

namespace {

namespace fs = std::filesystem;

struct Outputs {
  std::string vehicle;
  std::string csv;
  std::string header;
  std::string table;
  std::string plot;
};

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The grid size is a property of the [lqr] keys; report it against them like any other config error.
std::vector<double> checked_grid(const config::VehicleFile& f) {
  try {
    return lqr::grid_speeds(f.lqr);
  } catch (const lqr::LqrError& e) {
    throw config::ConfigError(f.path + ": lqr.speed_step_mps = " + lqr::exact_double(f.lqr.speed_step_mps) + ": " +
                              e.what());
  }
}

int run(const Outputs& o) {
  config::refuse_directory("--vehicle", o.vehicle);
  config::refuse_same_files({{"--vehicle", o.vehicle}},
                            {{"--csv", o.csv}, {"--header", o.header}, {"--table", o.table}, {"--plot", o.plot}});
  const config::VehicleFile file = config::load_vehicle_file(o.vehicle);
  (void)checked_grid(file);
  lqr::GainGrid grid;
  try {
    grid = lqr::generate_gain_grid(file.vehicle, file.lqr);
  } catch (const lqr::LqrError& e) {
    throw config::ConfigError(o.vehicle + ": " + e.what());  // the vehicle file cannot be solved: bad input
  }
  // The firmware checks every table against its vehicle model at start-up: one it would refuse is not written.
  {
    auto table = std::make_unique<core::GainTable>();
    lqr::fill_table(grid, *table);
    config::check_gain_trust(*table, "the gains solved from " + o.vehicle, file, file.controller, file.lqr.period_s,
                             "");
  }
  const std::uint64_t hash = grid.identity.input_hash;

  config::StagedFiles staged;
  config::StagedFiles scratch;  // the plot's input data: never committed, removed on return
  const std::string csv = lqr::gains_csv(grid);
  if (!o.csv.empty()) staged.stage_text(o.csv, csv, "--csv");
  if (!o.header.empty()) {
    const std::string h = lqr::gains_header(file.name, file.lqr, grid, fs::path(o.vehicle).filename().string());
    staged.stage_text(o.header, h, "--header");
  }
  if (!o.table.empty()) {
    const std::vector<std::byte> blob = lqr::gains_blob(grid);
    staged.stage_text(o.table, std::string_view(reinterpret_cast<const char*>(blob.data()), blob.size()), "--table");
  }
  if (!o.plot.empty()) {
    const std::string png = staged.stage(o.plot, "--plot");
    const std::string data = scratch.stage_text(o.plot + ".data.csv", csv, "--plot");
    const std::string title = file.name + " (" + config::to_string(file.lqr.discretization) + ")";
    const std::string cmd = shell_quote(LATCTL_PYTHON) + " " + shell_quote(LATCTL_PLOT_SCRIPT) + " --csv " +
                            shell_quote(data) + " --out " + shell_quote(png) + " --title " + shell_quote(title);
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "latctl gaingen: plotting failed (%s); nothing written\n", cmd.c_str());
      return kExitFailure;
    }
  }
  staged.commit();

  char r_text[160];
  if (file.lqr.r_scheduled()) {
    std::snprintf(r_text, sizeof r_text, "R(v) = %g*(1+(v/%g)^%g), %g..%g", file.lqr.r, file.lqr.r_reference_speed_mps,
                  file.lqr.r_speed_exponent, file.lqr.r_at(grid.speeds_mps.front()),
                  file.lqr.r_at(grid.speeds_mps.back()));
  } else {
    std::snprintf(r_text, sizeof r_text, "R = %g", file.lqr.r);
  }
  std::printf(
      "gaingen %s (%s, T=%g s, %s): %zu entries, grid %g..%g m/s step %g, solve %.2f ms, "
      "worst %d doubling iterations, input hash 0x%016" PRIx64 "\n",
      file.name.c_str(), config::to_string(file.lqr.discretization), file.lqr.period_s, r_text, grid.speeds_mps.size(),
      grid.speeds_mps.front(), grid.speeds_mps.back(), file.lqr.speed_step_mps, grid.solve_seconds * 1e3,
      grid.worst_iterations, hash);
  return kExitOk;
}

}  // namespace

void add_gaingen_command(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("gaingen", "Solve the exact LQR gain table of a vehicle file");
  auto o = std::make_shared<Outputs>();
  cmd->add_option("--vehicle", o->vehicle, "Vehicle TOML file ([vehicle] and [lqr])")->required();
  cmd->add_option("--csv", o->csv, "Write the table as CSV (speed_mps,k_ed,k_ed_dot,k_ephi,k_ephi_dot)");
  cmd->add_option("--header", o->header, "Write a C++ header with the table as constexpr data");
  cmd->add_option("--table", o->table, "Write the binary table (start-up override file for the firmware)");
  cmd->add_option("--plot", o->plot, "Write a PNG plot of the four gains against speed");
  cmd->callback([o, &ctx] { run_guarded(ctx, "gaingen", [&] { return run(*o); }); });
}

}  // namespace latctl::cli
