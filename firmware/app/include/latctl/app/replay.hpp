// Trace replay: the firmware cycle (same RX checks, step and TX encoding as latctl-fw) driven by a candump log on
// the log's own clock. Cycles tick every loop period (FwCycle::period_ns(), 10 ms) from the first frame's
// timestamp; cycle k consumes every frame stamped up to its tick and emits what latctl-fw would have sent at that
// tick. Nothing reads a wall clock, so two
// runs on the same input give the same bytes. Host side: allocates and throws (CandumpError, ConfigError).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "latctl/app/fw_config.hpp"
#include "latctl/app/fw_cycle.hpp"
#include "latctl/config/json_writer.hpp"

namespace latctl::app {

struct ReplayOptions {
  std::string in;                // candump log ("-" = stdin)
  std::string out;               // candump -l output ("-" = stdout); empty: nothing written
  std::string interface_filter;  // only frames logged on this interface; empty: all
  // For a port on several buses: the log's interface of each bus (index = bus); frames on other interfaces are
  // skipped. Empty: every frame (after interface_filter) is on bus 0.
  std::vector<std::string> bus_interfaces;
  std::string tx_interface = "can0";  // interface name written on the output lines
  double max_gap_s = 600.0;           // a longer silence in the trace is an error (a corrupt timestamp would
                                      // otherwise mean billions of cycles)
  // Called after every cycle with its tick (trace clock) and the cycle (e.g. for the inputs CSV); may throw.
  std::function<void(std::int64_t tick_ns, const FwCycle& fw)> on_cycle;
};

struct ReplaySummary {
  std::string input;
  std::uint64_t frames_in = 0;               // frames read from the trace
  std::uint64_t frames_other_interface = 0;  // skipped by interface_filter (counted as ignored)
  // The trace's own STEERING_COMMAND frames (a recording of a bus latctl was on holds the commands it sent): they
  // are the output being recomputed, not an input, so they do not reach the RX checks, where they would be the
  // relay-malfunction fault (counted as ignored).
  std::uint64_t frames_own_command = 0;
  std::uint64_t frames_ignored = 0;  // unknown ids, error frames, other interfaces
  std::uint64_t frames_rejected = 0;
  std::uint64_t frames_accepted = 0;
  std::uint64_t frames_out = 0;
  std::uint64_t frames_out_of_order = 0;  // stamped before the previous frame (processed in the current cycle)
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
};

// ReplayOptions::bus_interfaces for a firmware configuration: its [firmware] interfaces (the log interface of each
// of the port's buses, all present: load_fw_config checks), or empty for a single-bus port without them. Throws
// config::ConfigError for a port on several buses without interfaces, and when `interface_filter` (--interface, a
// manifest's interface column) is given as well: a filter of one interface would drop the port's other buses.
[[nodiscard]] std::vector<std::string> replay_bus_interfaces(const FwConfig& cfg, const Port& port,
                                                             const std::string& interface_filter);

// Runs the replay on an already configured cycle. Throws candump::CandumpError for a bad input line (with its
// line number) or a write error, and std::runtime_error for a gap longer than max_gap_s.
ReplaySummary run_replay(FwCycle& fw, const ReplayOptions& options);

// The summary as one JSON object: cycles, frames_in, frames_ignored, frames_rejected (with a breakdown by class),
// frames_out, time in each mode, mode transitions, the fault bits seen (cycles each), per-message RX counts.
// write_replay_summary writes it as the next value of `w`; replay_summary_json is it alone, in report_writer()'s
// layout (fw_report.hpp).
void write_replay_summary(config::JsonWriter& w, const ReplaySummary& s, const FwCycle& fw);
[[nodiscard]] std::string replay_summary_json(const ReplaySummary& s, const FwCycle& fw);

}  // namespace latctl::app
