// The firmware configuration file (latctl-fw --config, latctl replay --config): which vehicle, which controller
// settings, which gain table, which bus, the RX-check tuning and the real-time options. Loading validates every
// key (errors name the file, key and value: ConfigError, exit 2 in the front ends); building turns a loaded
// file into a configured FwCycle. Start-up only: allocates and throws.
//
//   [firmware]  vehicle (path, relative to this file), gain_table (optional override), gain_table_required, bus
//   [rx]        *_timeout_periods, lane_pair_window_s, e2e_error_weight, e2e_threshold, max_frames_per_cycle
//   [rt]        priority, cpu, lock_memory, timer_slack_ns
//   [controller] optional here; otherwise the vehicle file's [controller] (not both)
// docs/firmware.md lists every key with its default.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "latctl/app/fw_cycle.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/params/firmware.hpp"

namespace latctl::app {

// [rt]; keys, defaults and ranges declared in latctl/params/rt.def.
struct RtOptions {
  int priority = params::default_of<int>(params::kRt, "priority");  // SCHED_FIFO 1..99; 0 = leave the scheduler alone
  int cpu = params::default_of<int>(params::kRt, "cpu");            // pin to this CPU; -1 = no pinning
  bool lock_memory = params::default_of<bool>(params::kRt, "lock_memory");  // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::int64_t timer_slack_ns = params::default_of<std::int64_t>(params::kRt, "timer_slack_ns");  // 0: kernel's
};

struct FwConfig {
  std::string path;                  // the firmware file itself
  std::string vehicle_path;          // resolved against the firmware file's folder
  config::VehicleFile vehicle;
  core::ControllerParams controller;
  std::string controller_source;     // where [controller] came from (for the start-up report)
  std::optional<std::string> gain_table_path;  // resolved
  bool gain_table_required = false;  // a bad override is fatal instead of falling back to the built-in table
  std::string bus;                   // bus spec; empty: must come from --bus
  FwCycleParams cycle;
  RtOptions rt;
};

// Throws config::ConfigError naming the file, key and value.
[[nodiscard]] FwConfig load_fw_config(const std::string& path);

enum class GainSource : std::uint8_t { kBuiltin, kOverride, kBuiltinAfterRejectedOverride };

struct GainSelection {
  std::unique_ptr<core::GainTable> table;
  GainSource source = GainSource::kBuiltin;
  std::string description;  // what is in use and why (printed at start-up)
};

// The gain table the configuration asks for. An override file that is missing or rejected by the binary format
// checks is reported on `warnings` and the built-in table stays in use, unless gain_table_required is set (then
// ConfigError). The built-in table is only used for the vehicle it was generated for: another vehicle without a
// usable override is a ConfigError.
[[nodiscard]] GainSelection select_gain_table(const FwConfig& cfg, std::ostream& warnings);

// A configured cycle for the file (the gain table selected as above). Throws ConfigError when the controller or
// the RX table refuse the configuration.
struct ConfiguredCycle {
  std::unique_ptr<FwCycle> cycle;
  GainSelection gains;
};
[[nodiscard]] ConfiguredCycle build_cycle(const FwConfig& cfg, std::ostream& warnings);

}  // namespace latctl::app
