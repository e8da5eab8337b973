// The gain table compiled into the firmware (generated from LATCTL_DEFAULT_VEHICLE at build time) and its
// metadata. It is used only for a vehicle file whose input hash is its own (app/gain_selection.hpp), never because
// of a vehicle name. Firmware-side: no heap, no exceptions, no I/O.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "latctl/core/gain_table.hpp"

namespace latctl::builtin_gains {

struct Info {
  const char* source_file;  // the vehicle file it was generated from (file name only)
  const char* vehicle_name;
  const char* discretization;  // "zoh" or "tustin"
  double period_s;
  std::array<double, 4> q;
  double r;
  double speed_min_mps;
  double speed_max_mps;
  double speed_step_mps;
  std::uint64_t input_hash;
  std::size_t entries;
};

[[nodiscard]] const Info& info() noexcept;

// Loads the compiled-in table and its identity (input hash, period) into `table` (status ok unless the generated
// data were invalid, which the build's own generator cannot produce; checked anyway since the table goes through
// the same validation as a file).
[[nodiscard]] core::GainTable::Status load(core::GainTable& table) noexcept;

}  // namespace latctl::builtin_gains
