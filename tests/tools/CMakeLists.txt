# Tests of the tools layer; each helper appends its own latctl_add_gtest block.

# Offline LQR and gain-table tooling.
latctl_add_gtest(latctl_lqr_tests LABEL tools
  SOURCES lqr_test.cpp lqr_scipy_test.cpp gain_accuracy_test.cpp builtin_gains_test.cpp estimator_scipy_test.cpp
  LIBS latctl::lqr latctl::builtin_gains)
target_compile_definitions(latctl_lqr_tests PRIVATE LATCTL_TEST_DEFAULT_VEHICLE="${LATCTL_DEFAULT_VEHICLE}")
latctl_add_gtest(latctl_gaingen_cli_tests LABEL tools
  SOURCES gaingen_cli_test.cpp
  LIBS latctl::lqr)
add_dependencies(latctl_gaingen_cli_tests latctl)

# Plant simulator: road, vehicle, EPS, sensors, scenarios.
latctl_add_gtest(latctl_plant_tests LABEL tools
  SOURCES plant_road_test.cpp plant_iso3888_test.cpp plant_vehicle_test.cpp plant_eps_test.cpp
          plant_torque_eps_test.cpp plant_sensor_test.cpp plant_scenario_test.cpp plant_plant_test.cpp
  LIBS latctl::plant)

# Closed-loop simulation: vehicle-side frames, metrics and limit audit, baseline laws, the ECU (the firmware's
# cycle for every controller), the suite's invariants, determinism, the gain-table check, the robustness campaign
# and the CLI.
latctl_add_gtest(latctl_sim_tests LABEL tools
  SOURCES sim_frames_test.cpp sim_metrics_test.cpp sim_laws_test.cpp sim_ecu_test.cpp sim_suite_test.cpp
          sim_gains_test.cpp sim_campaign_test.cpp sim_can_log_test.cpp sim_estimator_test.cpp
  LIBS latctl::sim latctl::lqr latctl::fwcycle)
add_dependencies(latctl_sim_tests latctl)

# SIL on the Toyota ports (latctl sim --port), against Toyota's limits on the bus; reads the shared CAN data.
latctl_add_gtest(latctl_sim_port_tests LABEL tools
  SOURCES sim_port_test.cpp
  LIBS latctl::sim latctl::plant latctl::fwhost)

# The simulator's limit audit and the HIL command audit against the golden table of the steering limits, and the
# table against the script that writes it (both scripts read the build's share/latctl/params.json).
latctl_add_gtest(latctl_limits_golden_tools_tests LABEL tools
  SOURCES limits_golden_test.cpp
  LIBS latctl::sim latctl::config)
add_dependencies(latctl_limits_golden_tools_tests latctl_params_json)

# HIL plant: the real-time loop's start-up rule, scenario grid, frames and command timing on a scripted bus.
latctl_add_gtest(latctl_hil_tests LABEL tools
  SOURCES hil_plant_test.cpp
  LIBS latctl::hil latctl::dbc_latctl)
add_dependencies(latctl_hil_tests latctl)

# Corpus replay: the manifest, per-trace outputs through the CLI, sharding, the report and the diff.
latctl_add_gtest(latctl_fleet_tests LABEL tools
  SOURCES fleet_replay_test.cpp fleet_report_test.cpp fleet_diff_test.cpp
  LIBS latctl::fleet latctl::hal nlohmann_json::nlohmann_json)
add_dependencies(latctl_fleet_tests latctl)

# The standing fault campaign: every fault class through the firmware cycle, judged against docs/safety.md's table,
# the frames decoded by hand and checked against the golden limits, and the CLI.
latctl_add_gtest(latctl_faults_tests LABEL tools
  SOURCES faults_test.cpp
  LIBS latctl::faults)
add_dependencies(latctl_faults_tests latctl)

# No data loss, no misleading output, in every command: failed runs, outputs that are inputs, folders given as
# files, Riccati failures, control characters (docs/safety.md, "Outputs that are inputs").
latctl_add_gtest(latctl_no_loss_tests LABEL tools
  SOURCES no_loss_cli_test.cpp
  LIBS latctl::core)
add_dependencies(latctl_no_loss_tests latctl latctl-fw)
