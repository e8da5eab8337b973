// Gain-table selection and its identity check.
#include "latctl/app/gain_selection.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/gain_identity.hpp"
#include "latctl/config/gain_trust.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/core/gain_table_blob.hpp"

namespace latctl::app {

namespace fs = std::filesystem;
using config::ConfigError;

namespace {

// Plain paths stay readable; anything a shell would split or expand is single-quoted.
std::string shell_word(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789_-./+,:@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string seconds(double s) {
  char buf[40];
  (void)std::snprintf(buf, sizeof buf, "%.17g s", s);  // 40 bytes hold any %.17g
  return buf;
}

std::string describe(const core::GainTable& t) {
  return std::to_string(t.size()) + " entries, input hash " + config::hash_text(t.identity().input_hash) + ", period " +
         seconds(t.identity().period_s);
}

}  // namespace

std::string gaingen_command(const std::string& vehicle_path, const std::string& table_path) {
  return "latctl gaingen --vehicle " + shell_word(vehicle_path) + " --table " + shell_word(table_path);
}

std::string default_table_path(const std::string& vehicle_path) {
  fs::path p(vehicle_path);
  p.replace_extension(".gains.bin");
  return p.string();
}

std::unique_ptr<core::GainTable> read_gain_table_file(const std::string& file, const std::string& vehicle_path) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec || !fs::exists(st)) {
    throw ConfigError(file + ": gain table: cannot open (no such file). Make a table for " + vehicle_path +
                      " with: " + gaingen_command(vehicle_path, file));
  }
  // A FIFO or a device would block or never end; a directory is not a table.
  if (!fs::is_regular_file(st)) throw ConfigError(file + ": gain table: not a regular file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file + ": gain table: cannot open");
  const std::size_t limit = core::gain_blob_size(core::kGainTableCapacity);
  std::vector<char> bytes(limit + 1);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto n = static_cast<std::size_t>(in.gcount());
  if (in.bad()) throw ConfigError(file + ": gain table: read error");
  if (n > limit) {
    throw ConfigError(file + ": gain table: larger than any gain table (" + std::to_string(limit) + " bytes at most)");
  }
  auto table = std::make_unique<core::GainTable>();
  const core::BlobResult r =
      core::decode_gain_table(std::span<const std::byte>(reinterpret_cast<const std::byte*>(bytes.data()), n), *table);
  if (r.ok()) return table;
  std::string why = file + ": gain table rejected: " + core::to_string(r.status);
  if (r.status == core::BlobStatus::kNonFinite || r.status == core::BlobStatus::kNotMonotonic ||
      r.status == core::BlobStatus::kOutOfRange) {
    why += " at entry " + std::to_string(r.entry);
  }
  if (r.status == core::BlobStatus::kBadVersion) {
    why += "; the file has version " + std::to_string(r.version);
    if (r.version < core::kGainBlobVersion) {
      why += ", which carries neither the sample period nor the input hash this build checks";
    }
  }
  throw ConfigError(why + ". Make a table for " + vehicle_path + " with: " + gaingen_command(vehicle_path, file));
}

void check_gain_identity(const core::GainTable& table, const std::string& table_name, const std::string& remake_path,
                         const config::VehicleFile& vehicle, const LoopPeriod& loop) {
  const std::uint64_t want = config::gain_input_hash(vehicle);
  const std::uint64_t have = table.identity().input_hash;
  if (have != want) {
    throw ConfigError(table_name + ": input hash " + config::hash_text(have) + " does not match the vehicle file " +
                      vehicle.path + " (input hash " + config::hash_text(want) +
                      "): the gains were made from other [vehicle] or [lqr] values. Make a matching table with: " +
                      gaingen_command(vehicle.path, remake_path));
  }
  const double p = table.identity().period_s;
  if (!(std::fabs(p - loop.period_s) <= 1e-9 * loop.period_s)) {
    throw ConfigError(table_name + ": solved for a period of " + seconds(p) + " (lqr.period_s of " + vehicle.path +
                      "), but the loop runs every " + seconds(loop.period_s) + " (" + loop.source +
                      "): give controller.nominal_period_s the table's period, or change lqr.period_s and remake the "
                      "table with: " +
                      gaingen_command(vehicle.path, remake_path));
  }
  config::check_gain_trust(table, table_name, vehicle,
                           loop.controller != nullptr ? *loop.controller : vehicle.controller, loop.period_s,
                           gaingen_command(vehicle.path, remake_path));
}

GainSelection select_gain_table(const config::VehicleFile& vehicle, const std::optional<std::string>& table_path,
                                const LoopPeriod& loop, const std::string& where) {
  GainSelection sel;
  if (table_path) {
    sel.table = read_gain_table_file(*table_path, vehicle.path);
    check_gain_identity(*sel.table, *table_path, *table_path, vehicle, loop);
    sel.source = GainSource::kFile;
    sel.description = "gain table " + *table_path + " (" + describe(*sel.table) + "; made for " + vehicle.path + ")";
    return sel;
  }
  const builtin_gains::Info& builtin = builtin_gains::info();
  sel.table = std::make_unique<core::GainTable>();
  const core::GainTable::Status s = builtin_gains::load(*sel.table);
  if (s != core::GainTable::Status::kOk) {
    throw ConfigError(std::string("the built-in gain table is invalid: ") + core::to_string(s));
  }
  const std::string name = std::string("the built-in gain table (made from ") + builtin.source_file + ")";
  const std::string remake = default_table_path(vehicle.path);
  try {
    check_gain_identity(*sel.table, name, remake, vehicle, loop);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string(e.what()) + ", and name it in " + where);
  }
  sel.source = GainSource::kBuiltin;
  sel.description = name + " (" + describe(*sel.table) + "; matches " + vehicle.path + ")";
  return sel;
}

}  // namespace latctl::app
