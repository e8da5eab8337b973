# Tests of the app layer; each helper appends its own latctl_add_gtest block.

# Firmware cycle: RX checks, store, TX, the cycle on the memory bus, replay, the gain table's identity check,
# latctl-fw start-up.
latctl_add_gtest(app_rx_checks_test LABEL app
  SOURCES rx_checks_test.cpp rx_table_test.cpp rx_checks_edges_test.cpp
  LIBS latctl::fwcycle)

latctl_add_gtest(app_fw_cycle_test LABEL app
  SOURCES fw_cycle_test.cpp
  LIBS latctl::fwcycle latctl::config latctl::builtin_gains)

# The TX guard: its limits against the golden table, every rule, and the cycle's wire values in saturation.
latctl_add_gtest(app_tx_guard_test LABEL app
  SOURCES tx_guard_test.cpp
  LIBS latctl::fwcycle latctl::config latctl::builtin_gains latctl::dbc_latctl)

# Own binary: the allocation counter replaces malloc and operator new.
latctl_add_gtest(app_fw_cycle_alloc_test LABEL app
  SOURCES fw_cycle_alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::fwcycle latctl::config latctl::builtin_gains)

# Replay in-process and through `latctl replay` (the CLI is built with the test).
latctl_add_gtest(app_replay_test LABEL app
  SOURCES replay_test.cpp
  LIBS latctl::fwhost latctl::hal)
add_dependencies(app_replay_test latctl)

# latctl-fw as a process (the executable is built with the test, and `latctl gaingen` for its tables).
latctl_add_gtest(app_fw_process_test LABEL app
  SOURCES fw_process_test.cpp
  LIBS latctl::hal)
add_dependencies(app_fw_process_test latctl-fw latctl)

# Gain-table selection against the vehicle file (tables made by `latctl gaingen`, built with the test).
latctl_add_gtest(app_gain_selection_test LABEL app
  SOURCES gain_selection_test.cpp
  LIBS latctl::fwhost)
add_dependencies(app_gain_selection_test latctl)

latctl_add_gtest(app_tx_stats_config_test LABEL app
  SOURCES tx_and_stats_test.cpp
  LIBS latctl::fwhost)

# When latctl-fw feeds the service watchdog; own binary for the allocation counter.
latctl_add_gtest(app_loop_health_test LABEL app
  SOURCES loop_health_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::fwcycle)

# latctl-fw under a service manager's notification socket (the executable is built with the test).
latctl_add_gtest(app_fw_service_test LABEL app
  SOURCES fw_service_test.cpp
  LIBS latctl::hal)
add_dependencies(app_fw_service_test latctl-fw)

# Vehicle ports: the port files, their checks against the DBC, and the Toyota RAV4 port on the real recording (with
# the build's shipped gain table of that vehicle).
latctl_add_gtest(app_port_test LABEL app
  SOURCES port_file_test.cpp rav4_port_test.cpp
  LIBS latctl::fwhost latctl::hal)
add_dependencies(app_port_test latctl_shipped_gain_tables latctl)

latctl_add_gtest(app_port_bus_options_test LABEL app
  SOURCES port_bus_options_test.cpp
  LIBS latctl::fwhost)

latctl_add_gtest(app_port_tx_test LABEL app
  SOURCES port_tx_test.cpp
  LIBS latctl::fwhost)
