// The simulation loop.
#include "latctl/sim/sim_run.hpp"

#include <chrono>
#include <cmath>
#include <span>
#include <stdexcept>

#include "latctl/app/gain_selection.hpp"
#include "latctl/app/port_file.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/gain_identity.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/core/types.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/memory_bus.hpp"
#include "latctl/lqr/lqr.hpp"
#include "latctl/plant/plant.hpp"
#include "latctl/sim/port_vehicle.hpp"
#include "latctl/sim/trace_row.hpp"

namespace latctl::sim {

const char* to_string(ControllerKind k) noexcept {
  switch (k) {
    case ControllerKind::kLqr: return "lqr";
    case ControllerKind::kApollo: return "apollo";
    case ControllerKind::kStanley: return "stanley";
    case ControllerKind::kPurePursuit: return "pure_pursuit";
  }
  return "?";
}

const std::vector<ControllerKind>& all_controllers() {
  static const std::vector<ControllerKind> all{ControllerKind::kLqr, ControllerKind::kApollo, ControllerKind::kStanley,
                                               ControllerKind::kPurePursuit};
  return all;
}

ControllerKind parse_controller(const std::string& name) {
  for (ControllerKind k : all_controllers()) {
    if (name == to_string(k)) return k;
  }
  throw config::ConfigError("--controller: unknown controller \"" + name +
                            "\" (known: lqr, apollo, stanley, pure_pursuit)");
}

SimSetup load_sim_setup(const std::string& vehicle_path, const SimSetupOptions& options) {
  const config::VehicleFile file = config::load_vehicle_file(vehicle_path);
  SimSetup s;
  s.vehicle_path = vehicle_path;
  s.vehicle_name = file.name;
  s.vehicle = file.vehicle;
  s.lqr = file.lqr;
  s.plant = plant::plant_params(file);
  s.controller = file.controller;
  s.baselines.apollo.lqr = file.lqr;
  const app::LoopPeriod loop{file.controller.nominal_period_s, "controller.nominal_period_s of " + vehicle_path};
  if (options.gain_table) {
    std::shared_ptr<core::GainTable> table = app::read_gain_table_file(*options.gain_table, vehicle_path);
    app::check_gain_identity(*table, *options.gain_table, *options.gain_table, file, loop);
    s.table_description = "gain table " + *options.gain_table + " (input hash " +
                          config::hash_text(table->identity().input_hash) + "; made for " + vehicle_path + ")";
    s.table = std::move(table);
  } else if (options.solve_gains) {
    auto table = std::make_shared<core::GainTable>();
    try {
      lqr::fill_table(lqr::generate_gain_grid(file.vehicle, file.lqr), *table);
    } catch (const lqr::LqrError& e) {
      throw config::ConfigError(vehicle_path + ": " + e.what());
    }
    // Made from this very file, so the hash holds by construction; the period check is the real one here.
    app::check_gain_identity(*table, "the gain table solved from " + vehicle_path,
                             app::default_table_path(vehicle_path), file, loop);
    s.table_description =
        "gains solved from " + vehicle_path + " (input hash " + config::hash_text(table->identity().input_hash) + ")";
    s.table = std::move(table);
  }
  return s;
}

core::ControllerParams controller_params_for(const SimSetup& setup, const plant::Scenario& scenario) {
  core::ControllerParams p = setup.controller;
  if (scenario.relaxed_limits) {
    p.max_lateral_accel_mps2 = scenario.relaxed_limits->max_lateral_accel_mps2;
    p.max_lateral_jerk_mps3 = scenario.relaxed_limits->max_lateral_jerk_mps3;
  }
  return p;
}

LimitModel limit_model_for(const SimSetup& setup, const plant::Scenario& scenario) {
  const core::ControllerParams p = controller_params_for(setup, scenario);
  return LimitModel{setup.vehicle, p.max_lateral_accel_mps2, p.max_lateral_jerk_mps3};
}

std::vector<std::string> attach_car_port(SimSetup& setup, const std::string& port_path) {
  config::refuse_directory("--port", port_path);
  app::LoadedPort loaded = app::load_port_file(port_path);
  if (!loaded.port.car_command()) {
    throw config::ConfigError(port_path + ": the port " + std::string(loaded.port.port_name()) +
                              " sends no car command message ([port] transmit = \"angle\" or \"torque\"): "
                              "there is nothing for the simulated EPS to follow");
  }
  setup.port = std::make_shared<const app::Port>(loaded.port);
  setup.port_path = port_path;
  return loaded.warnings;
}

plant::PlantParams plant_params_for(const SimSetup& setup) {
  plant::PlantParams p = setup.plant;
  const bool torque_port = setup.port && setup.port->tx == app::PortTxKind::kTorque;
  if (p.steering.mode == plant::SteeringMode::kTorque && !torque_port) {
    throw config::ConfigError(setup.vehicle_path +
                              ": [plant.steering] mode = \"torque\": a torque EPS takes a torque port's command "
                              "(--port, e.g. ports/toyota_rav4_tssp.toml)");
  }
  if (torque_port) p.steering.mode = plant::SteeringMode::kTorque;
  return p;
}

MetricsSpec metrics_spec_for(const SimSetup& setup, const plant::Scenario& scenario) {
  MetricsSpec m;
  m.period_s = setup.controller.nominal_period_s;
  m.settle_band_m = scenario.settle_band_m;
  m.initial_offset_m = scenario.initial.lateral_offset_m;
  if (scenario.steady_state) {
    m.has_steady_window = true;
    m.steady_from_s_m = scenario.steady_state->from_s_m;
    m.steady_to_s_m = scenario.steady_state->to_s_m;
  }
  return m;
}

std::unique_ptr<Ecu> make_ecu(const SimSetup& setup, const plant::Scenario& scenario, ControllerKind k) {
  const core::ControllerParams p = controller_params_for(setup, scenario);
  const core::VehicleParams& v = setup.vehicle;
  const app::Port* port = setup.port.get();
  switch (k) {
    case ControllerKind::kLqr:
      if (!setup.table) throw std::logic_error("lqr needs a gain table (SimSetupOptions::solve_gains)");
      return std::make_unique<Ecu>(v, p, *setup.table, port);
    case ControllerKind::kApollo:
      return std::make_unique<Ecu>(v, p, std::make_unique<ApolloLaw>(v, setup.baselines.apollo), port);
    case ControllerKind::kStanley:
      return std::make_unique<Ecu>(v, p, std::make_unique<StanleyLaw>(v, setup.baselines.stanley), port);
    case ControllerKind::kPurePursuit:
      return std::make_unique<Ecu>(v, p, std::make_unique<PurePursuitLaw>(v, setup.baselines.pure_pursuit), port);
  }
  throw std::logic_error("unknown controller kind");
}

RunResult run_scenario(const SimSetup& setup, const plant::Scenario& scenario, ControllerKind k,
                       std::optional<std::uint64_t> seed, bool record_bus) {
  const auto wall0 = std::chrono::steady_clock::now();
  // The estimator's first frames (its covariance still the start's) are left out of the NIS.
  constexpr double kNisFrom_s = 2.0;
  double nis_sum = 0.0;
  RunResult res;
  res.scenario = scenario.name;
  res.controller = k;
  res.seed = seed.value_or(scenario.seed);
  res.stress = scenario.stress;

  hal::ManualClock clock(0);
  hal::MemoryBus bus("sim", clock);
  auto vehicle_node = bus.connect("vehicle");
  auto ecu_node = bus.connect("ecu");
  // A listener that only receives: what a candump on this bus would record (both sides, in bus order).
  auto log_node = record_bus ? bus.connect("log") : nullptr;
  for (hal::CanBus* node : {static_cast<hal::CanBus*>(vehicle_node.get()), static_cast<hal::CanBus*>(ecu_node.get()),
                            static_cast<hal::CanBus*>(log_node.get())}) {
    if (node && (!node->open() || !node->activate())) {
      throw std::runtime_error("in-memory bus: cannot open " + node->name());
    }
  }

  const bool torque_port = setup.port && setup.port->tx == app::PortTxKind::kTorque;
  plant::Plant plant(setup.plant_vehicle.value_or(setup.vehicle), plant_params_for(setup), scenario, res.seed);
  const std::unique_ptr<Ecu> ecu = make_ecu(setup, scenario, k);
  VehicleFrameEncoder encoder;
  EcuFrameDecoder decoder;
  std::optional<PortVehicle> car;
  if (setup.port) car.emplace(*setup.port);
  const auto send_all = [&](const std::vector<hal::CanFrame>& fs) {
    for (const hal::CanFrame& f : fs) {
      clock.set_ns(f.timestamp_ns);
      (void)vehicle_node->send(f);
    }
  };
  std::vector<hal::CanFrame> frames;
  std::array<hal::CanFrame, 64> rx{};

  const double period = setup.controller.nominal_period_s;
  const auto cycles = static_cast<std::int64_t>(std::floor(scenario.duration_s / period + 1e-9)) + 1;
  res.trace.reserve(static_cast<std::size_t>(cycles));
  for (std::int64_t i = 0; i < cycles; ++i) {
    const std::int64_t now_ns = i * std::llround(period * 1e9);
    const double t = static_cast<double>(now_ns) * 1e-9;
    plant.advance_to(t);

    // Vehicle side: every message published since the last cycle, on the bus at its publish time. A car port's
    // messages go out at their own periods, each from the values published before it was due.
    for (const plant::SensorMessage& m : plant.take_messages()) {
      frames.clear();
      if (car) {
        car->publish_due(std::llround(plant::publish_time_s(m) * 1e9) - 1, frames);
        car->take(m, frames);
      } else {
        encoder.encode(m, frames);
      }
      send_all(frames);
    }
    if (car) {
      frames.clear();
      car->publish_due(now_ns, frames);
      send_all(frames);
    }
    clock.set_ns(now_ns);
    ecu->cycle(*ecu_node, now_ns);

    // The EPS and the vehicle read the controller's frames; the EPS acts on the newest accepted command.
    for (;;) {
      const std::size_t n = vehicle_node->receive(std::span<hal::CanFrame>(rx.data(), rx.size()));
      for (std::size_t j = 0; j < n; ++j) {
        if (car) {
          car->read(rx[j]);
        } else {
          (void)decoder.decode(rx[j]);
        }
      }
      if (n < rx.size()) break;
    }
    if (car) {
      const PortCommandRx& c = car->command();
      if (c.valid && c.time_ns == now_ns) {
        if (torque_port) {
          plant.command_steering_torque(c.fraction, c.request);
        } else {
          plant.command_steering(c.value * core::kRadPerDeg, c.request);
        }
      }
    } else {
      const SteeringCommandRx& cmd = decoder.command();
      if (cmd.valid && cmd.time_ns == now_ns) plant.command_steering(cmd.swa_cmd_deg * core::kRadPerDeg, cmd.request);
    }

    if (log_node) {
      for (;;) {
        const std::size_t n = log_node->receive(std::span<hal::CanFrame>(rx.data(), rx.size()));
        res.bus_log.insert(res.bus_log.end(), rx.begin(), rx.begin() + static_cast<std::ptrdiff_t>(n));
        if (n < rx.size()) break;
      }
    }

    TraceRow row = make_trace_row(t, plant.truth(), decoder, encoder);
    row.swa_cmd_ctrl_deg = ecu->outputs().swa_cmd_deg;
    if (ecu->outputs().diag.est_frame && t >= kNisFrom_s) {
      ++res.stats.estimator_frames;
      nis_sum += ecu->outputs().diag.est_nis;
    }
    if (car) {
      // A car's bus carries no LATCTL_STATUS: mode, fault bits and the controller's error come from the firmware.
      // A torque port's wire value is a torque: the angle command column is the controller's.
      const core::Outputs& o = ecu->outputs();
      fill_port_columns(*car, torque_port, row);
      if (torque_port) row.swa_cmd_deg = o.swa_cmd_deg;
      row.swa_cmd_ctrl_deg = o.swa_cmd_deg;
      row.mode = o.mode;
      row.fault_bits = o.fault_bits;
      row.e_lat_ctrl_m = o.diag.e_d_m;
    }
    fill_jerk(res.trace.empty() ? nullptr : &res.trace.back(), row);
    res.trace.push_back(row);
  }

  if (log_node && log_node->health().counters.rx_dropped != 0) {
    throw std::runtime_error("bus recording lost " + std::to_string(log_node->health().counters.rx_dropped) +
                             " frames (listener queue full)");
  }
  res.summary = summarize(res.trace, metrics_spec_for(setup, scenario), limit_model_for(setup, scenario));
  if (res.stats.estimator_frames > 0) {
    res.stats.estimator_mean_nis = nis_sum / static_cast<double>(res.stats.estimator_frames);
  }
  res.stats.vehicle_tx = encoder.stats();
  res.stats.ecu_frames = decoder.stats();
  if (car) {
    res.stats.vehicle_tx = car->lane_stats();
    res.stats.vehicle_tx.frames = car->stats().frames;
    res.stats.ecu_frames.commands = car->stats().commands;
    res.stats.ecu_frames.bad_checksum = car->stats().bad_commands;
    res.stats.ecu_frames.counter_errors = car->stats().counter_errors;
    res.stats.ecu_frames.ignored = car->stats().ignored;
  }
  res.stats.ecu_rx = ecu->rx_counters();
  res.stats.bus_frames = bus.frames_carried();
  res.stats.cycles = static_cast<std::uint64_t>(cycles);
  if (const auto* apollo = dynamic_cast<const ApolloLaw*>(ecu->law())) res.stats.apollo = apollo->stats();
  res.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace latctl::sim
