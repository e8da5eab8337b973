// `latctl plant --vehicle F.toml --scenario NAME --bus socketcan:vcan0 [--duration S] --out DIR`: the HIL plant
// (tools/hil) in real time on a CAN bus, against a controller in another process; writes the same trace.csv and
// summary.json as `latctl sim`. Exit codes: 0 the scenario ran to its end, 1 it did not (the controller never
// appeared, a signal stopped it), 2 bad input or the bus cannot be opened. Unlike `latctl sim`, a count in the
// row audit (metrics.limit_violations) is not an exit code: on the plant's own 10 ms grid it also counts the two
// clocks slipping against each other (docs/hil.md); the HIL checks audit the firmware's commands on its own timing.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/printable.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/hal/bus_factory.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/rt_setup.hpp"
#include "latctl/hil/realtime_plant.hpp"
#include "latctl/plant/scenario.hpp"
#include "latctl/sim/report.hpp"
#include "latctl/sim/trace.hpp"

namespace latctl::cli {

namespace {

volatile std::sig_atomic_t g_plant_stop = 0;
extern "C" void on_plant_stop(int) { g_plant_stop = 1; }

struct PlantOptions {
  std::string vehicle;
  std::string scenario;
  std::string bus = "socketcan:vcan0";
  std::string out;
  double duration_s = 0.0;
  std::optional<std::uint64_t> seed;
  double wait_controller_s = 30.0;
  int rt_priority = 0;
  bool lock_memory = false;
  std::string gain_table;  // the table the controller under test runs with: checked against --vehicle
};

void report_rt(const char* what, const hal::RtStatus& s) {
  std::cerr << "latctl plant: rt: " << what << ": " << (s.ok ? "" : "NOT APPLIED, continuing without: ") << s.message
            << "\n";
}

int run_plant_command(const PlantOptions& o) {
  // The plant runs no controller, so it needs no gains; a table it is given is the one the controller under test
  // runs with, and a HIL run of another car's gains is refused before the bus is touched.
  sim::SimSetupOptions so;
  so.solve_gains = false;
  if (!o.gain_table.empty()) so.gain_table = o.gain_table;
  config::refuse_directory("--vehicle", o.vehicle);
  if (plant::is_scenario_path(o.scenario)) config::refuse_directory("--scenario", o.scenario);
  config::refuse_directory("--gain-table", o.gain_table);
  config::refuse_inputs_in_output_dir(
      {{"--vehicle", o.vehicle}, {"--gain-table", o.gain_table}, {"--scenario", plant::resolve_scenario(o.scenario)}},
      {"--out", o.out}, {"trace.csv", "summary.json"});
  const sim::SimSetup setup = sim::load_sim_setup(o.vehicle, so);
  if (setup.table) std::cerr << "latctl plant: the controller's " << setup.table_description << "\n";
  const plant::Scenario scenario = plant::load_scenario_file(plant::resolve_scenario(o.scenario));
  if (!(o.duration_s >= 0.0) || o.duration_s > scenario.duration_s + 1e-9) {
    throw config::ConfigError("--duration " + std::to_string(o.duration_s) + ": must be in [0, " +
                              std::to_string(scenario.duration_s) + "] s (the scenario's length; 0 = all of it)");
  }
  if (!(o.wait_controller_s >= 0.0)) throw config::ConfigError("--wait-controller: must be >= 0 s");
  if (o.rt_priority < 0 || o.rt_priority > 99) throw config::ConfigError("--rt-priority: must be 0 (off) or 1..99");
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec || !std::filesystem::is_directory(o.out))
    throw config::ConfigError("--out " + o.out + ": cannot create directory");

  const hal::BusSpec spec = hal::parse_bus_spec(o.bus);
  hal::MonotonicClock clock;
  hal::MemoryBusRegistry memory(clock);
  hal::BusContext context;
  std::vector<hal::socketcan::RxId> ids;
  for (std::uint32_t id : hil::controller_frame_ids()) ids.push_back({id, false});
  context.rx_ids = ids;  // a vehicle's EPS and gateway listen to these two frames only
  context.memory = &memory;
  const std::unique_ptr<hal::CanBus> bus = hal::make_bus(spec, context);
  if (!bus->open() || !bus->activate()) {
    throw config::ConfigError("--bus " + spec.text + ": cannot be opened: " + bus->status_message() + " (" +
                              hal::to_string(bus->health().state) + ")");
  }

  struct sigaction sa {};
  sa.sa_handler = on_plant_stop;
  sigemptyset(&sa.sa_mask);
  (void)::sigaction(SIGINT, &sa, nullptr);
  (void)::sigaction(SIGTERM, &sa, nullptr);
  if (o.rt_priority > 0) report_rt("SCHED_FIFO", hal::set_fifo_priority(o.rt_priority));
  if (o.lock_memory) report_rt("mlockall", hal::lock_memory());

  hil::RealtimePlantOptions ro;
  ro.duration_s = o.duration_s;
  ro.seed = o.seed;
  ro.wait_controller_s = o.wait_controller_s;
  const hil::RealtimePlantResult r = hil::run_realtime_plant(setup, scenario, *bus, ro, &g_plant_stop, std::cerr);
  bus->deactivate();
  bus->close();

  config::StagedFiles staged;
  sim::write_trace_csv(o.out + "/trace.csv", r.run.trace, staged);
  staged.stage_text(o.out + "/summary.json", hil::hil_summary_json(r, setup.vehicle_name));
  staged.commit();
  if (r.controller_missing) {
    std::fprintf(stderr,
                 "latctl plant: no LATCTL_STATUS from a controller on %s within %.1f s; the scenario did not "
                 "start (wrote %s/summary.json)\n",
                 spec.text.c_str(), o.wait_controller_s, o.out.c_str());
    return kExitFailure;
  }
  const sim::Summary& s = r.run.summary;
  const hil::RealtimePlantStats& st = r.stats;
  std::printf(
      "plant %s (seed %llu) on %s: %llu cycles, max|e| %.3f m, rms %.3f m, plant-grid limit audit %llu; "
      "%llu commands, longest gap %.1f ms; plant wake-up p99 %.0f us, %llu late ticks\n",
      config::printable(r.run.scenario).c_str(), static_cast<unsigned long long>(r.run.seed), spec.text.c_str(),
      static_cast<unsigned long long>(st.ticks), s.max_abs_lateral_error_m, s.rms_lateral_error_m,
      static_cast<unsigned long long>(s.limit_violations),
      static_cast<unsigned long long>(st.controller_frames.commands), st.max_command_gap_ms, st.wake_latency.p99_us,
      static_cast<unsigned long long>(st.late_ticks));
  std::printf("wrote %s/trace.csv, %s/summary.json\n", o.out.c_str(), o.out.c_str());
  if (st.stopped_early) {
    std::fprintf(stderr, "latctl plant: stopped by a signal after %llu of the scenario's cycles\n",
                 static_cast<unsigned long long>(st.ticks));
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void add_plant_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<PlantOptions>();
  auto* cmd = app.add_subcommand("plant",
                                 "HIL plant: the simulated vehicle in real time on a CAN bus, against a "
                                 "controller in another process (latctl-fw)");
  cmd->add_option("--vehicle", o->vehicle, "vehicle TOML ([vehicle], [lqr], [plant], [controller])")->required();
  cmd->add_option("--scenario", o->scenario, "scenario name (tools/scenarios/NAME.toml) or file")->required();
  cmd->add_option("--bus", o->bus, "bus spec: socketcan:IFACE (memory:NAME and null for tests)")->capture_default_str();
  cmd->add_option("--duration", o->duration_s, "run only the first S seconds of the scenario (0: all of it)");
  cmd->add_option("--seed", o->seed, "noise seed (default: the scenario's)");
  cmd->add_option("--out", o->out, "directory for trace.csv and summary.json")->required();
  cmd->add_option("--wait-controller", o->wait_controller_s,
                  "seconds to wait for the controller's first LATCTL_STATUS before scenario time starts (0: start at "
                  "once)")
      ->capture_default_str();
  cmd->add_option("--gain-table", o->gain_table,
                  "the binary gain table the controller under test runs with (latctl-fw's [firmware] gain_table): "
                  "refused unless made from --vehicle");
  cmd->add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority 1..99 for the plant (0: normal scheduling)");
  cmd->add_flag("--mlock", o->lock_memory, "mlockall before the run");
  cmd->callback([&ctx, o] { run_guarded(ctx, "plant", [&] { return run_plant_command(*o); }); });
}

}  // namespace latctl::cli
