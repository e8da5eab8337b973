# Command sources shared by both executables. A command that needs generated code goes in LATCTL_CLI_FULL.
set(LATCTL_CLI_BOOTSTRAP_SOURCES)
set(LATCTL_CLI_BOOTSTRAP_LIBS latctl::config)
# gaingen / gains: the offline LQR library; the plot goes through Debian's python.
list(APPEND LATCTL_CLI_BOOTSTRAP_SOURCES cmd_gaingen.cpp cmd_gains.cpp)
list(APPEND LATCTL_CLI_BOOTSTRAP_LIBS latctl::lqr)
set_source_files_properties(cmd_gaingen.cpp PROPERTIES COMPILE_DEFINITIONS
  "LATCTL_PYTHON=\"${LATCTL_PYTHON}\";LATCTL_PLOT_SCRIPT=\"${PROJECT_SOURCE_DIR}/scripts/plot_gains.py\"")
set(LATCTL_CLI_FULL_SOURCES)
set(LATCTL_CLI_FULL_LIBS)
# dbc: info and codegen in the bootstrap (CMake generates the latctl.dbc tables with it); decode
# needs the candump reader, so only the full `latctl` links the HAL.
list(APPEND LATCTL_CLI_BOOTSTRAP_SOURCES cmd_dbc.cpp)
list(APPEND LATCTL_CLI_BOOTSTRAP_LIBS latctl::dbc latctl::hash)
list(APPEND LATCTL_CLI_FULL_LIBS latctl::hal)
# params: params.json and the docs tables from the parameter declarations (firmware/params); the build writes
# share/latctl/params.json with it (below).
list(APPEND LATCTL_CLI_BOOTSTRAP_SOURCES cmd_params.cpp)
# replay: the firmware cycle (firmware/app) on a candump trace.
list(APPEND LATCTL_CLI_FULL_SOURCES cmd_replay.cpp cmd_port.cpp)
list(APPEND LATCTL_CLI_FULL_LIBS latctl::fwhost)
# replay --manifest, replay-report, replay-diff: corpus replay (tools/fleet).
list(APPEND LATCTL_CLI_FULL_SOURCES cmd_fleet.cpp)
list(APPEND LATCTL_CLI_FULL_LIBS latctl::fleet)
# sim: the closed-loop simulator and scenario suite; plots through Debian's python.
list(APPEND LATCTL_CLI_FULL_SOURCES cmd_sim.cpp)
list(APPEND LATCTL_CLI_FULL_LIBS latctl::sim)
set_source_files_properties(cmd_sim.cpp PROPERTIES COMPILE_DEFINITIONS
  "LATCTL_PYTHON=\"${LATCTL_PYTHON}\";LATCTL_SCRIPTS_DIR=\"${PROJECT_SOURCE_DIR}/scripts\";LATCTL_DEFAULT_VEHICLE=\"${LATCTL_DEFAULT_VEHICLE}\"")
# plant: the HIL plant in real time on a CAN bus.
list(APPEND LATCTL_CLI_FULL_SOURCES cmd_plant.cpp)
list(APPEND LATCTL_CLI_FULL_LIBS latctl::hil)
# faults: the fault campaign through the firmware cycle (tools/faults).
list(APPEND LATCTL_CLI_FULL_SOURCES cmd_faults.cpp)
list(APPEND LATCTL_CLI_FULL_LIBS latctl::faults)

# latctl-bootstrap: the generator subset of `latctl`, built first so CMake can run it to generate sources
# (the gain-table header, the latctl.dbc codec tables) that the full `latctl` and `latctl-fw` compile in.
add_executable(latctl-bootstrap main.cpp ${LATCTL_CLI_BOOTSTRAP_SOURCES})
target_compile_definitions(latctl-bootstrap PRIVATE LATCTL_BOOTSTRAP LATCTL_PROJECT_VERSION="${PROJECT_VERSION}")
target_link_libraries(latctl-bootstrap PRIVATE CLI11::CLI11 ${LATCTL_CLI_BOOTSTRAP_LIBS} latctl::warnings)
# A cross build generates with the build machine's generator (cmake/HostTools.cmake): its own is not needed.
if(CMAKE_CROSSCOMPILING)
  set_target_properties(latctl-bootstrap PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

add_executable(latctl main.cpp ${LATCTL_CLI_BOOTSTRAP_SOURCES} ${LATCTL_CLI_FULL_SOURCES})
target_link_libraries(latctl PRIVATE CLI11::CLI11 ${LATCTL_CLI_BOOTSTRAP_LIBS} ${LATCTL_CLI_FULL_LIBS}
                      latctl::version latctl::warnings)

# The parameter declarations as JSON, for scripts (the HIL command audit, plots): build/share/latctl/params.json.
set(LATCTL_PARAMS_JSON ${CMAKE_BINARY_DIR}/share/latctl/params.json)
file(GLOB LATCTL_PARAM_DEFS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/params/include/latctl/params/*)
add_custom_command(
  OUTPUT ${LATCTL_PARAMS_JSON}
  COMMAND ${LATCTL_BOOTSTRAP_COMMAND} params --json ${LATCTL_PARAMS_JSON}
  DEPENDS ${LATCTL_BOOTSTRAP_DEPENDS} ${LATCTL_PARAM_DEFS}
  COMMENT "Writing share/latctl/params.json from the parameter declarations"
  VERBATIM)
add_custom_target(latctl_params_json ALL DEPENDS ${LATCTL_PARAMS_JSON})
