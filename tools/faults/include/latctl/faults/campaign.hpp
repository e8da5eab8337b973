// The standing fault campaign (`latctl faults`, docs/safety.md "The fault campaign"). Each run drives the firmware's
// own cycle (app::FwCycle, configured from a firmware file exactly as latctl-fw and `latctl replay` configure it) on
// a queue bus and a simulated clock, with a synthetic car on a straight road: 20 m/s, both lane lines 1.8 m to
// either side, EPS ready and following the requested angle, the LKA switch on. Once the cycle has been ACTIVE for
// a settling time, one fault class is injected for a fixed number of cycles and then removed; the run measures the
// reaction on the wire (the frames the cycle sends, decoded with the latctl.dbc codec) and whether and how the
// controller recovers. Deterministic: nothing reads a clock, so two runs give the same rows.
// The specification the rows are judged against is the table in docs/safety.md (spec.hpp reads it).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "latctl/app/fw_config.hpp"

namespace latctl::faults {

struct CampaignOptions {
  double speed_mps = 20.0;           // the car's true speed (the wire limits are judged at it)
  double curve_radius_m = 0.0;       // the road: 0 straight, > 0 a left curve, < 0 a right one
  int max_engage_cycles = 300;       // the baseline must reach ACTIVE within this
  int settle_cycles = 50;            // ACTIVE for this long before the fault
  int fault_cycles = 250;            // how long the fault lasts (longer than the slowest reaction: lane hold + ramp)
  int auto_recovery_cycles = 200;    // after the fault: recovery without touching the switch within this
  int switch_off_cycles = 10;        // then the switch is turned off for this long (two LKA_REQUEST frames) ...
  int toggle_recovery_cycles = 100;  // ... and on again; recovery within this after the first switch-on frame
  // Called after every cycle that ran with its number (from 1; a loop stall skips numbers) and what it sent.
  std::function<void(const std::string& fault_class, int cycle, const app::TxFrames& tx)> on_cycle;
};

// One row of the result: what happened to one fault class.
struct FaultRow {
  std::string fault_class;
  bool engaged = false;                   // the baseline reached ACTIVE (otherwise nothing else is meaningful)
  bool detected = false;                  // a fault bit, an RX rejection or drop, or a mode change
  std::string detected_by;                // "fault:speed_invalid+rx:bad_checksum+mode" ('+'-joined, stable names)
  int cycles_to_mode_change = -1;         // from the cycle that received the first faulty frame (= cycle 1); -1: none
  std::string mode_after = "ACTIVE";      // the first mode other than ACTIVE (or ACTIVE when it never left)
  int cycles_to_request_off = -1;         // to the first STEERING_COMMAND with the request bit off; -1: never
  int reengagements_during_fault = 0;     // entries into ACTIVE while the fault was still on (intermittent data)
  bool limits_held = true;                // every command inside the wire limits (recomputed independently)
  std::uint64_t limit_violations = 0;     // commands outside them
  std::uint64_t guard_interventions = 0;  // frames the TX guard replaced during the run
  bool recovered = false;                 // ACTIVE with the request bit on again after the fault was removed
  int recovery_cycles = -1;               // after the fault end (auto) or the first switch-on frame (toggle); -1: never
  bool needed_toggle = false;             // recovery only after the switch went off and on
  bool well_formed = true;                // every output frame: right length, CRC and counter sequence
  std::uint64_t malformed_frames = 0;
  std::uint64_t commands = 0;  // STEERING_COMMAND frames judged
};

// The fault classes the campaign knows, in the order it runs them (docs/safety.md describes each).
[[nodiscard]] const std::vector<std::string>& fault_classes();

// Runs one class (throws std::invalid_argument for an unknown name) or all of them on a configured cycle.
[[nodiscard]] FaultRow run_fault(app::FwCycle& fw, const app::FwConfig& cfg, const std::string& fault_class,
                                 const CampaignOptions& options = {});
[[nodiscard]] std::vector<FaultRow> run_campaign(app::FwCycle& fw, const app::FwConfig& cfg,
                                                 const CampaignOptions& options = {});

// faults.csv (header + one line per row) and faults.md (a table), as strings.
[[nodiscard]] std::string to_csv(const std::vector<FaultRow>& rows);
[[nodiscard]] std::string to_markdown(const std::vector<FaultRow>& rows);

// Writes DIR/faults.csv and DIR/faults.md, each to a temporary file renamed on success (DIR is created). Throws
// std::runtime_error naming the file on a write error.
void write_outputs(const std::string& dir, const std::vector<FaultRow>& rows);

}  // namespace latctl::faults
