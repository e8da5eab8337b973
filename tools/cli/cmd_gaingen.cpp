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

#include <unistd.h>

#include "commands.hpp"
#include "latctl/config/gain_trust.hpp"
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

// Temporary files that are removed unless committed (renamed onto their targets).
class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles() {
    std::error_code ec;
    for (const auto& s : staged_) fs::remove(s.temp, ec);
    for (const auto& t : scratch_) fs::remove(t, ec);
  }

  // A temporary path in the target's directory (same file system, so the final rename is atomic).
  fs::path stage(const std::string& target) {
    const fs::path t = temp_for(target);
    staged_.push_back({t, target});
    return t;
  }
  fs::path scratch(const std::string& near, const std::string& suffix) {
    const fs::path t = temp_for(near).string() + suffix;
    scratch_.push_back(t);
    return t;
  }

  void commit() {
    for (auto& s : staged_) {
      std::error_code ec;
      fs::rename(s.temp, s.target, ec);
      if (ec) throw std::runtime_error(s.target + ": cannot write: " + ec.message());
    }
    staged_.clear();
  }

 private:
  static fs::path temp_for(const std::string& target) {
    const fs::path p(target);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw config::ConfigError(target + ": directory '" + dir.string() + "' does not exist");
    return dir / ("." + p.filename().string() + ".tmp" + std::to_string(::getpid()));
  }
  struct Staged {
    fs::path temp;
    std::string target;
  };
  std::vector<Staged> staged_;
  std::vector<fs::path> scratch_;
};

void write_file(const fs::path& path, const void* data, std::size_t size, const std::string& target) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.close();
  if (!f) throw std::runtime_error(target + ": cannot write");
}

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
  const config::VehicleFile file = config::load_vehicle_file(o.vehicle);
  (void)checked_grid(file);
  lqr::GainGrid grid;
  try {
    grid = lqr::generate_gain_grid(file.vehicle, file.lqr);
  } catch (const lqr::LqrError& e) {
    std::fprintf(stderr, "latctl gaingen: %s: %s\n", o.vehicle.c_str(), e.what());
    return kExitFailure;
  }
  // The firmware checks every table against its vehicle model at start-up: one it would refuse is not written.
  {
    auto table = std::make_unique<core::GainTable>();
    lqr::fill_table(grid, *table);
    config::check_gain_trust(*table, "the gains solved from " + o.vehicle, file, file.controller, file.lqr.period_s,
                             "");
  }
  const std::uint64_t hash = grid.identity.input_hash;

  StagedFiles staged;
  const std::string csv = lqr::gains_csv(grid);
  if (!o.csv.empty()) write_file(staged.stage(o.csv), csv.data(), csv.size(), o.csv);
  if (!o.header.empty()) {
    const std::string h = lqr::gains_header(file.name, file.lqr, grid, fs::path(o.vehicle).filename().string());
    write_file(staged.stage(o.header), h.data(), h.size(), o.header);
  }
  if (!o.table.empty()) {
    const std::vector<std::byte> blob = lqr::gains_blob(grid);
    write_file(staged.stage(o.table), blob.data(), blob.size(), o.table);
  }
  if (!o.plot.empty()) {
    const fs::path png = staged.stage(o.plot);
    const fs::path data = staged.scratch(o.plot, ".csv");
    write_file(data, csv.data(), csv.size(), o.plot);
    const std::string title = file.name + " (" + config::to_string(file.lqr.discretization) + ")";
    const std::string cmd = shell_quote(LATCTL_PYTHON) + " " + shell_quote(LATCTL_PLOT_SCRIPT) + " --csv " +
                            shell_quote(data.string()) + " --out " + shell_quote(png.string()) + " --title " +
                            shell_quote(title);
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
