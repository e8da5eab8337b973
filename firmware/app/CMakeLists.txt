# firmware/app: the firmware's body. latctl_fwcycle is the reusable, allocation-free cycle (RX checks, latest-value
# store, TX encoding, the cycle function) that latctl-fw, `latctl replay`, the simulator and the HIL plant share.
add_library(latctl_fwcycle STATIC
  src/rx_checks.cpp
  src/latctl_rx.cpp
  src/port.cpp
  src/signal_store.cpp
  src/tx_encoder.cpp
  src/tx_guard.cpp
  src/port_tx.cpp
  src/port_tx_guard.cpp
  src/fw_cycle.cpp
  src/latency_histogram.cpp
  src/loop_health.cpp
)
add_library(latctl::fwcycle ALIAS latctl_fwcycle)
target_include_directories(latctl_fwcycle PUBLIC include)
target_link_libraries(latctl_fwcycle PUBLIC latctl::core latctl::hal latctl::dbc_codec
                      PRIVATE latctl::dbc_latctl latctl::warnings)
# Nothing in the cycle may throw: a problem becomes a counter, a health flag or a supervisor transition.
target_compile_options(latctl_fwcycle PRIVATE -fno-exceptions)

# latctl_fwhost: the host-side firmware pieces (configuration file, gain-table selection and its identity check,
# trace replay, JSON reports) shared by latctl-fw, `latctl replay` and the simulator's front ends. Start-up / offline code: it allocates and throws.
add_library(latctl_fwhost STATIC
  src/fw_config.cpp
  src/gain_selection.cpp
  src/fw_report.cpp
  src/replay.cpp
  src/inputs_csv.cpp
  src/port_file.cpp
  src/port_bus_options.cpp
)
add_library(latctl::fwhost ALIAS latctl_fwhost)
target_include_directories(latctl_fwhost PUBLIC include)
target_link_libraries(latctl_fwhost PUBLIC latctl::fwcycle latctl::config latctl::builtin_gains
                      PRIVATE latctl::dbc latctl::warnings)

# latctl-fw (build/bin/latctl-fw): the firmware executable.
add_executable(latctl-fw
  src/fw/main.cpp
  src/fw/fw_run.cpp
  src/fw/fw_stats.cpp
  src/fw/tx_log.cpp
  src/fw/service_link.cpp
)
target_link_libraries(latctl-fw PRIVATE latctl::fwhost latctl::hal latctl::version CLI11::CLI11 latctl::warnings)
