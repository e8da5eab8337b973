// Which gain table a front end runs with, and the check that it belongs to the vehicle file in use. Every front
// end that runs the controller (latctl-fw, `latctl replay`, `latctl sim`, `latctl plant --gain-table`) goes
// through here: the table's input hash must be the hash of the vehicle file (config::gain_input_hash), and the
// period it was solved for must be the loop's period. A table that fails either is refused (ConfigError, exit 2)
// with both hashes, both files and the `latctl gaingen` command that makes a matching table. There is no fallback:
// a configured table that is missing or bad stops start-up, and the built-in table is used only when its hash
// matches, never because of a name. Start-up only: allocates and throws.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/gain_table.hpp"

namespace latctl::app {

enum class GainSource : std::uint8_t { kBuiltin, kFile, kSolved };

struct GainSelection {
  std::unique_ptr<core::GainTable> table;
  GainSource source = GainSource::kBuiltin;
  std::string description;  // what is in use, with its hash and period (printed at start-up)
};

// The loop period the table is checked against, and where it was set (named in the error).
struct LoopPeriod {
  double period_s = 0.0;
  std::string source;  // e.g. "controller.nominal_period_s of car.toml"
  // The [controller] the table runs with (its engage speed range is what the grid must cover); null: the vehicle
  // file's own [controller].
  const core::ControllerParams* controller = nullptr;
};

// `latctl gaingen --vehicle V --table T`, each path shell-quoted where it needs to be.
[[nodiscard]] std::string gaingen_command(const std::string& vehicle_path, const std::string& table_path);

// Where a table for this vehicle file would go when none is named: beside it, NAME.gains.bin.
[[nodiscard]] std::string default_table_path(const std::string& vehicle_path);

// Reads and decodes a binary gain table (core/gain_table_blob.hpp). Throws ConfigError naming the file when it is
// missing, not a regular file, unreadable, larger than any table, or refused by the format checks; an older format
// version names the gaingen command that remakes it for `vehicle_path`.
[[nodiscard]] std::unique_ptr<core::GainTable> read_gain_table_file(const std::string& table_path,
                                                                    const std::string& vehicle_path);

// Throws ConfigError unless table.identity() has the vehicle file's input hash and the loop's period, and the
// gains pass the firmware's check against its own vehicle model (config::check_gain_trust). `table_name` names the
// table in the message (its file, or "the built-in gain table (...)"), `remake_path` is the --table of the gaingen
// command offered.
void check_gain_identity(const core::GainTable& table, const std::string& table_name, const std::string& remake_path,
                         const config::VehicleFile& vehicle, const LoopPeriod& loop);

// The firmware's rule. table_path given: that file, checked (no fallback). Otherwise the built-in table, checked.
// `where` says where a table is named (e.g. "[firmware] gain_table in fw.toml"), for the message that tells the
// user to make and name one.
[[nodiscard]] GainSelection select_gain_table(const config::VehicleFile& vehicle,
                                              const std::optional<std::string>& table_path, const LoopPeriod& loop,
                                              const std::string& where);

}  // namespace latctl::app
