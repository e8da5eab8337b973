// The firmware configuration file (latctl-fw --config, latctl replay --config): which vehicle, which controller
// settings, which gain table, which bus, the RX-check tuning and the real-time options. Loading validates every
// key (errors name the file, key and value: ConfigError, exit 2 in the front ends); building turns a loaded
// file into a configured FwCycle. Start-up only: allocates and throws.
//
//   [firmware]  vehicle (path, relative to this file), gain_table (a `latctl gaingen --table` file), bus,
//               port (a port file; absent: latctl's own matrix), interfaces = { BUS = "can0", ... }
//   [rx]        *_timeout_periods, lane_pair_window_s, e2e_error_weight, e2e_threshold, e2e_max_lost_frames,
//               max_frames_per_cycle
//   [rt]        priority, cpu, lock_memory, timer_slack_ns
//   [watchdog]  window_s, max_missed_deadlines, bus_fault_s (when the loop feeds the service watchdog)
//   [controller] optional here; otherwise the vehicle file's [controller] (not both)
// docs/firmware.md lists every key with its default.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latctl/app/fw_cycle.hpp"
#include "latctl/app/gain_selection.hpp"
#include "latctl/app/loop_health.hpp"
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
  std::string path;          // the firmware file itself
  std::string vehicle_path;  // resolved against the firmware file's folder
  config::VehicleFile vehicle;
  core::ControllerParams controller;
  std::string controller_source;               // where [controller] came from (for the start-up report)
  std::optional<std::string> gain_table_path;  // resolved; empty: the built-in table (if it is this vehicle's)
  std::string bus;                             // bus spec; empty: must come from --bus
  // [firmware] buses = { BUS = "SPEC", ... }: the spec of each of the port's buses (index = bus), for a port on
  // several buses; empty when not given. Not together with `bus`.
  std::vector<std::string> buses;
  std::optional<std::string> port_path;  // resolved; empty: the port `latctl` (dbc/latctl.dbc)
  std::shared_ptr<const Port> port;      // loaded from port_path (cycle.port points at it)
  std::string port_dbc_path;
  std::vector<std::string> port_warnings;  // the port DBC parser's warnings
  // The interface each of the port's buses is logged or received on (index = bus); empty: a single-bus port takes
  // every interface.
  std::vector<std::string> interfaces;
  FwCycleParams cycle;
  RtOptions rt;
  WatchdogParams watchdog;
};

// Throws config::ConfigError naming the file, key and value.
[[nodiscard]] FwConfig load_fw_config(const std::string& path);

// The gain table the configuration runs with (app/gain_selection.hpp): the gain_table file if one is named, else
// the built-in table; either only when its input hash is the vehicle file's and its period the loop's
// ([controller] nominal_period_s). Anything else is a ConfigError naming both hashes, both files and the
// `latctl gaingen` command that makes a matching table; there is no fallback to other gains.
[[nodiscard]] GainSelection select_gain_table(const FwConfig& cfg);

// A configured cycle for the file (the gain table selected as above). Throws ConfigError when the gain table is
// refused, or the controller or the RX table refuse the configuration.
struct ConfiguredCycle {
  std::unique_ptr<FwCycle> cycle;
  GainSelection gains;
};
[[nodiscard]] ConfiguredCycle build_cycle(const FwConfig& cfg);

}  // namespace latctl::app
