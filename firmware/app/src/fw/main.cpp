// latctl-fw: the lane-keeping controller firmware (docs/firmware.md).
//   latctl-fw --version
//   latctl-fw --config FILE.toml [--bus SPEC] [--duration S] [--rt-priority N] [--cpu N] [--no-mlock]
//             [--timer-slack-ns N] [--stats-json FILE] [--tx-log FILE]
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

#include "fw_run.hpp"
#include "latctl/version.hpp"

// Parse errors are caught below and fw::run catches its own; what is left (bad_alloc at start-up) may terminate.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  namespace fw = latctl::app::fw;
  fw::install_stop_handlers();  // the first thing: a stop signal during start-up still ends in the release
  CLI::App app{"latctl-fw: 100 Hz lane-keeping lateral controller firmware", "latctl-fw"};
  fw::RunOptions o;
  int rt_priority = 0;
  int cpu = -1;
  std::string slack;
  bool no_mlock = false;
  app.set_version_flag("--version", std::string("latctl-fw ") + latctl::version::kText);
  app.add_option("--config", o.config_path, "firmware configuration TOML (e.g. firmware/config/latctl-fw.toml)")
      ->required();
  app.add_option("--bus", o.bus,
                 "bus spec, overrides [firmware] bus: socketcan:IFACE, candump:FILE, memory:NAME, null; for a port on "
                 "several buses NAME=SPEC once per bus (overrides [firmware] buses)");
  auto* duration = app.add_option("--duration", o.duration_s,
                                  "run for S > 0 seconds, then release and exit (default: until SIGINT/SIGTERM)");
  auto* prio = app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority 1..99 (overrides [rt] priority)");
  auto* cpu_opt = app.add_option("--cpu", cpu, "pin the loop to this CPU (overrides [rt] cpu)");
  auto* slack_opt = app.add_option(
      "--timer-slack-ns", slack,
      "PR_SET_TIMERSLACK in ns, 0 (kernel default) up to the loop period (overrides [rt] timer_slack_ns)");
  app.add_flag("--no-mlock", no_mlock, "do not mlockall (overrides [rt] lock_memory)");
  app.add_option("--stats-json", o.stats_json, "also write the exit statistics (JSON) to this file");
  app.add_option("--tx-log", o.tx_log, "log every frame sent, in candump -l form");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  if (prio->count() > 0) o.rt_priority = rt_priority;
  if (cpu_opt->count() > 0) o.cpu = cpu;
  if (slack_opt->count() > 0) o.timer_slack_text = slack;
  o.duration_given = duration->count() > 0;
  if (no_mlock) o.lock_memory = false;
  return fw::run(o, std::cout, std::cerr);
}
