// `latctl gains`: prints the K the firmware will use at given speeds, through the firmware's own path: the table
// (generated from a vehicle file, or read from a binary table file) is encoded/decoded by the core's blob code
// into a core::GainTable and queried with GainTable::lookup, exactly as at start-up and in the 100 Hz loop.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/gain_table_blob.hpp"
#include "latctl/lqr/gain_outputs.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::cli {

namespace {

struct Options {
  std::string vehicle;
  std::string table;
  std::string speeds;  // parsed here, not by CLI11: an empty or partial field is an error, never skipped
};

std::vector<double> parse_speeds(const std::string& text) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string field = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = field.empty() ? 0.0 : std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(v) || v < 0.0) {
      throw config::ConfigError("--speed " + text + ": '" + field + "' is not a finite speed >= 0 m/s");
    }
    out.push_back(v);
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

std::vector<std::byte> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw config::ConfigError(path + ": cannot open");
  std::vector<char> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw config::ConfigError(path + ": read error");
  std::vector<std::byte> out(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) out[i] = static_cast<std::byte>(raw[i]);
  return out;
}

void load(const std::vector<std::byte>& blob, const std::string& source, core::GainTable& table) {
  const core::BlobResult r = core::decode_gain_table(blob, table);
  if (r.ok()) return;
  std::string msg = source + ": gain table rejected: " + core::to_string(r.status);
  if (r.status == core::BlobStatus::kBadVersion) {
    msg += " (file has version " + std::to_string(r.version) + "; `latctl gaingen --vehicle FILE.toml --table " +
           source + "` writes the current one)";
  }
  if (r.status == core::BlobStatus::kBadEntryCount) msg += " (file says " + std::to_string(r.entries) + ")";
  if (r.status == core::BlobStatus::kNonFinite || r.status == core::BlobStatus::kNotMonotonic ||
      r.status == core::BlobStatus::kOutOfRange) {
    msg += " at entry " + std::to_string(r.entry);
  }
  throw config::ConfigError(msg);
}

int run(const Options& o) {
  if (o.vehicle.empty() == o.table.empty()) throw config::ConfigError("give exactly one of --vehicle and --table");
  config::refuse_directory("--vehicle", o.vehicle);
  config::refuse_directory("--table", o.table);
  const std::vector<double> speeds_mps = parse_speeds(o.speeds);
  auto table = std::make_unique<core::GainTable>();  // 40 KB: not for the stack
  if (!o.vehicle.empty()) {
    const config::VehicleFile file = config::load_vehicle_file(o.vehicle);
    lqr::GainGrid grid;
    try {
      grid = lqr::generate_gain_grid(file.vehicle, file.lqr);
    } catch (const lqr::LqrError& e) {
      std::fprintf(stderr, "latctl gains: %s: %s\n", o.vehicle.c_str(), e.what());
      return kExitFailure;
    }
    load(lqr::gains_blob(grid), o.vehicle, *table);
  } else {
    load(read_bytes(o.table), o.table, *table);
  }

  std::printf("%s\n", lqr::kGainCsvHeader);
  for (double v : speeds_mps) {
    const core::Gain k = table->lookup(v);
    std::printf("%.17g,%.17g,%.17g,%.17g,%.17g\n", v, k(0), k(1), k(2), k(3));
    if (v < table->min_speed_mps() || v > table->max_speed_mps()) {
      std::fprintf(stderr, "latctl gains: %.17g m/s is outside the table's grid [%.17g, %.17g] m/s: clamped\n", v,
                   table->min_speed_mps(), table->max_speed_mps());
    }
  }
  return kExitOk;
}

}  // namespace

void add_gains_command(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("gains", "Print the gains the firmware's table lookup returns at given speeds");
  auto o = std::make_shared<Options>();
  auto* veh = cmd->add_option("--vehicle", o->vehicle, "Vehicle TOML file: the table is generated from it");
  auto* tab = cmd->add_option("--table", o->table, "Binary gain table file (as loaded by the firmware)");
  veh->excludes(tab);
  cmd->add_option("--speed", o->speeds, "Speed(s) in m/s, comma-separated: V[,V...]")->required();
  cmd->callback([o, &ctx] { run_guarded(ctx, "gains", [&] { return run(*o); }); });
}

}  // namespace latctl::cli
