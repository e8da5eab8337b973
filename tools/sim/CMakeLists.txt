# latctl_sim: closed-loop simulation (docs/sim.md). The vehicle side of the bus (sensor messages -> frames, the controller's
# frames -> EPS), the baseline laws, the simulated ECU (the firmware's own cycle, for lqr and every baseline), the
# run loop, metrics, the scenario suite and the robustness campaign. Host-only: it allocates, throws and uses threads.
add_library(latctl_sim STATIC
  src/vehicle_frames.cpp
  src/port_vehicle.cpp
  src/trace.cpp
  src/trace_row.cpp
  src/metrics.cpp
  src/control_laws.cpp
  src/ecu.cpp
  src/sim_run.cpp
  src/report.cpp
  src/suite.cpp
  src/campaign.cpp
)
add_library(latctl::sim ALIAS latctl_sim)
target_include_directories(latctl_sim PUBLIC include)
target_link_libraries(latctl_sim
  PUBLIC latctl::plant latctl::core latctl::config latctl::hal latctl::lqr latctl::fwhost
  PRIVATE latctl::dbc_latctl latctl::dbc_codec latctl::warnings)
