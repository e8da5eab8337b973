// The HIL plant: the simulated vehicle of tools/plant run in real time against a controller that is another
// process on a real CAN bus (latctl-fw over SocketCAN). It owns the real-time loop and the startup/end protocol;
// everything a run is judged by is shared with `latctl sim`: the frames (tools/sim vehicle_frames: the same
// encoder and EPS-side decoder), the trace rows and their CSV, and the metrics.
//
// What crosses the bus is all the two processes share: the plant sends the sensor frames and reads only
// STEERING_COMMAND and LATCTL_STATUS, as the EPS and the vehicle gateway of a real car would. On a car port
// (SimSetup::port, `latctl plant --port`) the plant is that car as `latctl sim --port` simulates it (port_vehicle.hpp):
// the car's own messages at their periods with its checksums, the camera's lane frames on the port's lane bus, each
// frame on the bus its `bus` field names (a hal::MultiBus for a port with several buses), and the car's command
// message read back as its EPS reads it (a torque port steers the plant's torque EPS). A car's bus carries no
// LATCTL_STATUS, so the trace's mode, fault_bits and e_lat_ctrl_m stay OFF, 0, 0 there, and a torque port's
// swa_cmd_deg is NaN (the wire carries a torque): the firmware's own statistics hold its modes.
//
// Time. Scenario time t = 0 is an absolute CLOCK_MONOTONIC instant; tick k is due at t0 + k * period (the loop
// period, [controller] nominal_period_s of the vehicle file: the grid `latctl sim` and latctl-fw run on)
// (hal::PeriodicTimer, absolute deadlines). At each tick the plant first takes every controller frame received
// since the last tick and applies each accepted command at the time the kernel stamped it on arrival (the plant is
// advanced to that instant first, so a command acts when it arrived, not when the plant happened to wake up),
// then advances to t_k, sends the sensor frames published up to t_k and records the trace row of t_k. Ticks the
// process slept through (an overrun) are worked off in order when it wakes, so the physics never skips and the
// trace keeps one row per period; the frames of such ticks go out late and the lateness is reported.
//
// Startup. The controller may start before or after the plant: the plant opens the bus and waits (up to
// wait_controller_s) for the controller's first LATCTL_STATUS before scenario time starts, so every run starts
// from the same state as the SIL run of the same scenario. On a car port the controller's sign of life is its
// command message, which it sends every period, requesting or not. End: the plant ends the scenario; stopping the
// controller is the harness's job.
#pragma once

#include <csignal>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "latctl/hal/can_bus.hpp"
#include "latctl/plant/scenario.hpp"
#include "latctl/sim/sim_run.hpp"
#include "latctl/sim/vehicle_frames.hpp"

namespace latctl::hil {

struct RealtimePlantOptions {
  double duration_s = 0.0;            // 0: the scenario's duration; otherwise at most that
  std::optional<std::uint64_t> seed;  // empty: the scenario's seed
  double wait_controller_s = 30.0;    // wait this long for the controller's first LATCTL_STATUS; 0: do not wait
};

// Nearest-rank distribution of per-tick times, microseconds.
struct TimeDistribution {
  std::uint64_t count = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
};

[[nodiscard]] TimeDistribution distribution_us(std::vector<std::int64_t> samples_ns);

struct RealtimePlantStats {
  std::int64_t start_monotonic_ns = 0;  // scenario time 0 on CLOCK_MONOTONIC (0: the run never started)
  std::int64_t start_realtime_ns = 0;   // the same instant on CLOCK_REALTIME, the clock candump stamps with
  double controller_wait_s = 0.0;       // from bus open until the first LATCTL_STATUS (0 when not waiting)
  bool controller_seen_before_start = false;
  std::uint64_t frames_discarded_at_start = 0;  // controller frames received before scenario time started

  std::uint64_t ticks = 0;             // trace rows
  std::uint64_t wakes = 0;             // timer wake-ups (< ticks when ticks were worked off late)
  std::uint64_t late_ticks = 0;        // ticks processed after the next one was already due
  std::uint64_t missed_deadlines = 0;  // deadlines the timer skipped (the process was not running)
  TimeDistribution wake_latency;       // wake-up minus deadline
  TimeDistribution tick_compute;       // work per wake-up (drain, physics, sends, row)
  TimeDistribution send_lateness;      // frame sent minus its publish time (scenario clock), per frame

  sim::VehicleTxStats frames_encoded{};  // sensor frames encoded (shared encoder's counters)
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_send_dropped = 0;  // queue full (ENOBUFS/EAGAIN): counted, the frame is lost
  std::uint64_t frames_send_failed = 0;   // bus fault / not active / invalid

  sim::EcuRxStats controller_frames{};  // what the EPS/gateway side accepted, rejected, ignored
  std::uint64_t commands_applied = 0;
  std::uint64_t commands_applied_late = 0;  // stamped before the plant's current time (applied at that time)
  double max_command_gap_ms = 0.0;          // longest time between two accepted commands during the run
  double first_command_s = -1.0;            // scenario time of the first accepted command (-1: none)
  double wall_time_s = 0.0;
  bool stopped_early = false;  // a signal ended the run before the scenario did
};

struct RealtimePlantResult {
  sim::RunResult run;  // scenario, seed, trace, summary (run.stats unused: SIL-only counters)
  RealtimePlantStats stats;
  std::string bus_spec;
  bool controller_missing = false;  // no LATCTL_STATUS within wait_controller_s: the run did not start
};

// Runs the scenario on an opened and activated bus. `stop` (set from a signal handler) ends the run early; what
// was recorded is still summarised. `log` gets progress lines. Throws std::runtime_error if the plant state
// becomes non-finite.
[[nodiscard]] RealtimePlantResult run_realtime_plant(const sim::SimSetup& setup, const plant::Scenario& scenario,
                                                     hal::CanBus& bus, const RealtimePlantOptions& options,
                                                     const volatile std::sig_atomic_t* stop, std::ostream& log);

// The receive filter a vehicle-side node needs: STEERING_COMMAND and LATCTL_STATUS only.
[[nodiscard]] std::vector<std::uint32_t> controller_frame_ids();

// summary.json of a HIL run: the same top-level keys and "metrics" object as `latctl sim` (sim::write_metrics),
// with "setup": "hil" and the real-time statistics under "stats".
[[nodiscard]] std::string hil_summary_json(const RealtimePlantResult& r, const std::string& vehicle_name);

}  // namespace latctl::hil
