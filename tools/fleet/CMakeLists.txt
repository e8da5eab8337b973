# latctl_fleet: replay of a trace corpus (docs/fleet.md): the manifest, the parallel per-trace replay through the
# firmware's own replay (firmware/app replay.cpp), the merged report and the diff of two corpus runs. Host-only: it
# allocates, throws and uses threads.
add_library(latctl_fleet STATIC
  src/manifest.cpp
  src/fleet_replay.cpp
  src/summary_reader.cpp
  src/report.cpp
  src/diff.cpp
)
add_library(latctl::fleet ALIAS latctl_fleet)
target_include_directories(latctl_fleet PUBLIC include)
target_link_libraries(latctl_fleet
  PUBLIC latctl::fwhost latctl::config
  PRIVATE Threads::Threads nlohmann_json::nlohmann_json latctl::dbc_latctl latctl::hal latctl::warnings)
