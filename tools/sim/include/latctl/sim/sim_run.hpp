// One closed-loop run, faster than real time: the plant (tools/plant) and a controller ECU on an in-memory CAN bus
// with a simulated clock. Per 10 ms cycle: the plant integrates up to the cycle time and publishes its sensor
// messages, the vehicle side puts them on the bus as frames stamped at their publish times, the ECU runs one cycle
// (RX checks, step, TX), the EPS reads STEERING_COMMAND back from the bus and the row of the trace is recorded.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latctl/app/port.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/hal/can_frame.hpp"
#include "latctl/plant/plant_params.hpp"
#include "latctl/plant/scenario.hpp"
#include "latctl/sim/control_laws.hpp"
#include "latctl/sim/ecu.hpp"
#include "latctl/sim/metrics.hpp"
#include "latctl/sim/trace.hpp"
#include "latctl/sim/vehicle_frames.hpp"

namespace latctl::sim {

enum class ControllerKind : std::uint8_t { kLqr, kApollo, kStanley, kPurePursuit };

[[nodiscard]] const char* to_string(ControllerKind k) noexcept;
// Throws config::ConfigError listing the known names.
[[nodiscard]] ControllerKind parse_controller(const std::string& name);
[[nodiscard]] const std::vector<ControllerKind>& all_controllers();

struct BaselineSettings {
  ApolloParams apollo;  // Apollo's default configuration; the period T from the vehicle file's [lqr]
  StanleyParams stanley;
  PurePursuitParams pure_pursuit;
};

// Everything a run needs besides the scenario, loaded once from the vehicle file.
struct SimSetup {
  std::string vehicle_path;
  std::string vehicle_name;
  core::VehicleParams vehicle{};  // what the controller is configured with (and the limit audit judges by)
  // The car the plant simulates when it is not the configured one (the robustness campaign); empty: `vehicle`.
  std::optional<core::VehicleParams> plant_vehicle;
  config::LqrSettings lqr{};
  core::ControllerParams controller{};
  plant::PlantParams plant{};
  // lqr's gain table (shared by parallel runs): solved from [lqr], or read from SimSetupOptions::gain_table; either
  // way checked against the vehicle file (input hash, period). Null when no table was asked for.
  std::shared_ptr<const core::GainTable> table;
  std::string table_description;  // what the table is, with its hash (printed by the front ends)
  BaselineSettings baselines{};
  // A car port (`latctl sim --port`): the firmware runs on that car's matrix and the vehicle side speaks it
  // (port_vehicle.hpp); a torque port steers the plant's torque EPS. Empty: latctl's own matrix.
  std::shared_ptr<const app::Port> port;
  std::string port_path;
};

struct SimSetupOptions {
  // A `latctl gaingen --table` file for lqr instead of solving [lqr]: the table the firmware would be given. Refused
  // (ConfigError, exit 2) unless it was made from this vehicle file and for its loop period.
  std::optional<std::string> gain_table;
  bool solve_gains = true;  // false: no table unless gain_table names one (the HIL plant runs no controller)
};

// Reads [vehicle], [lqr], [controller] and [plant], and solves or reads the gain table (SimSetupOptions), checked
// against the vehicle file like the firmware checks its table. Throws config::ConfigError / lqr::LqrError naming
// the file and the problem.
[[nodiscard]] SimSetup load_sim_setup(const std::string& vehicle_path, const SimSetupOptions& options = {});

// Loads a car port file into the setup for a closed loop on that car's matrix (`latctl sim --port`, `latctl plant
// --port`). Returns the DBC parser's warnings ("file:line: message") for the caller to print. Throws
// config::ConfigError naming the file: a directory, a port file or DBC that does not load, or a port that sends no
// car command message (nothing for the simulated EPS to follow).
std::vector<std::string> attach_car_port(SimSetup& setup, const std::string& port_path);

// The controller parameters a scenario runs with: the setup's, with a stress case's relaxed limits.
[[nodiscard]] core::ControllerParams controller_params_for(const SimSetup& setup, const plant::Scenario& scenario);
// The limits the audit holds that run to (the same numbers as the controller's, its own formula).
[[nodiscard]] LimitModel limit_model_for(const SimSetup& setup, const plant::Scenario& scenario);
[[nodiscard]] MetricsSpec metrics_spec_for(const SimSetup& setup, const plant::Scenario& scenario);
// The plant's parameters for the setup: a torque port steers the plant's torque EPS, latctl's matrix and an angle
// port its angle servo. Throws config::ConfigError for a vehicle file whose [plant.steering] asks for a torque EPS
// without a torque port.
[[nodiscard]] plant::PlantParams plant_params_for(const SimSetup& setup);

struct RunStats {
  VehicleTxStats vehicle_tx{};
  EcuRxStats ecu_frames{};  // what the vehicle side read back
  EcuRxCounters ecu_rx{};   // what the controller's RX checks did with the vehicle's frames
  std::uint64_t bus_frames = 0;
  std::uint64_t cycles = 0;
  ApolloStats apollo{};  // apollo only
  // The Kalman estimator's consistency: camera frames it corrected with from 2 s on, and their mean normalised
  // innovation squared (4 for a consistent filter: chi-square with 4 degrees of freedom).
  std::uint64_t estimator_frames = 0;
  double estimator_mean_nis = 0.0;
  double wall_time_s = 0.0;
};

struct RunResult {
  std::string scenario;
  ControllerKind controller = ControllerKind::kLqr;
  std::uint64_t seed = 0;
  bool stress = false;
  std::vector<TraceRow> trace;
  Summary summary;
  RunStats stats;
  std::vector<hal::CanFrame> bus_log;  // with record_bus: every frame on the bus, in bus order, simulated stamps
};

[[nodiscard]] std::unique_ptr<Ecu> make_ecu(const SimSetup& setup, const plant::Scenario& scenario, ControllerKind k);

// seed: the scenario file's seed when empty. record_bus: keep every frame both sides sent (RunResult::bus_log), e.g.
// as a candump trace for replay. Throws std::runtime_error if the plant becomes non-finite.
[[nodiscard]] RunResult run_scenario(const SimSetup& setup, const plant::Scenario& scenario, ControllerKind k,
                                     std::optional<std::uint64_t> seed = std::nullopt, bool record_bus = false);

}  // namespace latctl::sim
