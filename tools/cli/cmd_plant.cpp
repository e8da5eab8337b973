// `latctl plant --vehicle F.toml --scenario NAME --bus socketcan:vcan0 [--duration S] --out DIR`: the HIL plant
// (tools/hil) in real time on a CAN bus, against a controller in another process; writes the same trace.csv and
// summary.json as `latctl sim`. With --port FILE the plant is that car (its own frames, checksums and command
// message, on each of the port's buses: --bus NAME=SPEC per bus), as `latctl sim --port` simulates it. Exit codes: 0
// the scenario ran to its end, 1 it did not (the controller never appeared, a signal stopped it), 2 bad input or the
// bus cannot be opened. Unlike `latctl sim`, a count in the row audit (metrics.limit_violations) is not an exit code:
// on the plant's own 10 ms grid it also counts the two clocks slipping against each other (docs/hil.md); the HIL checks
// audit the firmware's commands on its own timing.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "latctl/app/port_bus_options.hpp"
#include "latctl/app/port_file.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/printable.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/hal/bus_factory.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/multi_bus.hpp"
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
  std::vector<std::string> buses;  // --bus: one SPEC, or NAME=SPEC per bus of --port's port
  std::string port;                // a car port file: the plant speaks that car's matrix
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
  config::refuse_inputs_in_output_dir({{"--vehicle", o.vehicle},
                                       {"--gain-table", o.gain_table},
                                       {"--port", o.port},
                                       {"--scenario", plant::resolve_scenario(o.scenario)}},
                                      {"--out", o.out}, {"trace.csv", "summary.json"});
  sim::SimSetup setup = sim::load_sim_setup(o.vehicle, so);
  if (setup.table) std::cerr << "latctl plant: the controller's " << setup.table_description << "\n";
  if (!o.port.empty()) {
    for (const std::string& w : sim::attach_car_port(setup, o.port))
      std::cerr << "latctl plant: warning: " << w << "\n";
    (void)sim::plant_params_for(setup);  // a torque EPS without a torque port: refused before the bus is opened
  }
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

  // The bus of each of the port's buses (latctl's matrix: one bus). A vehicle's EPS and gateway listen to the
  // controller's frames only: latctl's STEERING_COMMAND and LATCTL_STATUS, or the car's command message on its bus.
  std::vector<std::string> texts{"socketcan:vcan0"};
  if (setup.port) {
    texts = app::port_bus_options(o.buses, *setup.port, "--bus");
    for (std::size_t b = 0; b < texts.size(); ++b) {
      if (texts[b].empty()) {
        throw config::ConfigError("--bus: no spec for the port's bus '" + std::string(setup.port->bus_names[b].data()) +
                                  "': give --bus " + setup.port->bus_names[b].data() + "=SPEC for each bus of " +
                                  o.port);
      }
    }
  } else if (o.buses.size() > 1) {
    throw config::ConfigError("--bus: latctl's own matrix has one bus; several --bus need --port");
  } else if (!o.buses.empty()) {
    texts[0] = o.buses[0];
  }
  hal::MonotonicClock clock;
  hal::MemoryBusRegistry memory(clock);
  std::vector<std::unique_ptr<hal::CanBus>> members;
  std::string spec_text;
  for (std::size_t b = 0; b < texts.size(); ++b) {
    const hal::BusSpec spec = hal::parse_bus_spec(texts[b]);
    hal::BusContext context;
    std::vector<hal::socketcan::RxId> ids;
    if (!setup.port) {
      for (std::uint32_t id : hil::controller_frame_ids()) ids.push_back({id, false});
    } else if (b == 0) {  // the car's command message goes out on the port's first bus
      const dbc::MessageDesc& d = setup.port->tx_message.message.desc;
      ids.push_back({d.id, d.extended});
    }
    context.rx_ids = ids;
    context.memory = &memory;
    members.push_back(hal::make_bus(spec, context));
    if (b > 0) spec_text.push_back(' ');
    spec_text += setup.port ? std::string(setup.port->bus_names[b].data()) + "=" + spec.text : spec.text;
  }
  const std::unique_ptr<hal::CanBus> bus =
      members.size() == 1 ? std::move(members.front()) : std::make_unique<hal::MultiBus>(spec_text, std::move(members));
  if (!bus->open() || !bus->activate()) {
    throw config::ConfigError("--bus " + spec_text + ": cannot be opened: " + bus->status_message() + " (" +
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
                 "latctl plant: no %s from a controller on %s within %.1f s; the scenario did not "
                 "start (wrote %s/summary.json)\n",
                 setup.port ? setup.port->tx_message.message.name.data() : "LATCTL_STATUS", spec_text.c_str(),
                 o.wait_controller_s, o.out.c_str());
    return kExitFailure;
  }
  const sim::Summary& s = r.run.summary;
  const hil::RealtimePlantStats& st = r.stats;
  std::printf(
      "plant %s (seed %llu) on %s: %llu cycles, max|e| %.3f m, rms %.3f m, plant-grid limit audit %llu; "
      "%llu commands, longest gap %.1f ms; plant wake-up p99 %.0f us, %llu late ticks\n",
      config::printable(r.run.scenario).c_str(), static_cast<unsigned long long>(r.run.seed), spec_text.c_str(),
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
  cmd->add_option("--bus", o->buses,
                  "bus spec: socketcan:IFACE (memory:NAME and null for tests; default socketcan:vcan0); with --port, "
                  "NAME=SPEC for each of the port's buses");
  cmd->add_option("--port", o->port,
                  "a car port file (firmware/config/ports/*.toml, transmit angle or torque): the plant is that car on "
                  "its own matrix, as `latctl sim --port` simulates it");
  cmd->add_option("--duration", o->duration_s, "run only the first S seconds of the scenario (0: all of it)");
  cmd->add_option("--seed", o->seed, "noise seed (default: the scenario's)");
  cmd->add_option("--out", o->out, "directory for trace.csv and summary.json")->required();
  cmd->add_option("--wait-controller", o->wait_controller_s,
                  "seconds to wait for the controller's first LATCTL_STATUS (with --port: its command message) before "
                  "scenario time starts (0: start at once)")
      ->capture_default_str();
  cmd->add_option("--gain-table", o->gain_table,
                  "the binary gain table the controller under test runs with (latctl-fw's [firmware] gain_table): "
                  "refused unless made from --vehicle");
  cmd->add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority 1..99 for the plant (0: normal scheduling)");
  cmd->add_flag("--mlock", o->lock_memory, "mlockall before the run");
  cmd->callback([&ctx, o] { run_guarded(ctx, "plant", [&] { return run_plant_command(*o); }); });
}

}  // namespace latctl::cli
