// latctl-fw's run: start-up (config, bus, RT set-up), the 100 Hz loop on absolute CLOCK_MONOTONIC deadlines, the
// release on SIGINT/SIGTERM, the service manager's notifications (service_link.hpp), and the exit statistics.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "latctl/app/fw_config.hpp"
#include "latctl/app/latency_histogram.hpp"
#include "latctl/hal/rt_setup.hpp"
#include "service_link.hpp"

namespace latctl::app::fw {

struct RunOptions {
  std::string config_path;
  // --bus: one SPEC (overrides [firmware] bus), or NAME=SPEC once per bus of the port (overrides [firmware] buses).
  std::vector<std::string> bus;
  bool duration_given = false;                  // --duration given: run duration_s (> 0) seconds
  double duration_s = 0.0;                      // not given: until SIGINT/SIGTERM
  std::optional<int> rt_priority;               // override [rt] priority
  std::optional<int> cpu;                       // override [rt] cpu
  std::optional<bool> lock_memory;              // override [rt] lock_memory
  std::optional<std::string> timer_slack_text;  // override [rt] timer_slack_ns, as typed (checked by run())
  std::string stats_json;                       // write the exit statistics here too
  std::string tx_log;                           // candump -l log of every frame sent
};

struct RtReport {
  bool requested = false;
  hal::RtStatus status;
};

struct RunStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t missed_deadlines = 0;
  double duration_s = 0.0;
  std::string stop_reason;  // "duration" or "signal"
  std::string stop_signal;  // which one ("SIGHUP", ...), empty for "duration"
  LatencyHistogram wakeup;
  LatencyHistogram compute;
  RtReport priority, cpu, mlock, slack;
  ServiceReport service;
  std::uint64_t unhealthy_cycles = 0;    // cycles LoopHealth called unhealthy (the watchdog was not fed)
  std::uint64_t unhealthy_episodes = 0;  // times the loop became unhealthy
};

// Everything latctl-fw does; returns its exit code (0 ok, 2 start-up problem). `out` gets the exit statistics,
// `err` the start-up report and problems.
int run(const RunOptions& options, std::ostream& out, std::ostream& err);

// Catches every terminating signal (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1/2, SIGPIPE, SIGALRM, ...) as a stop
// request and unblocks them: run() then ends the loop within one period and sends the release. main() calls it
// first thing; run() again (harmless).
void install_stop_handlers() noexcept;

}  // namespace latctl::app::fw
