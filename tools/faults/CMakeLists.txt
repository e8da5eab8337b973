# latctl_faults: the standing fault campaign (`latctl faults`, docs/safety.md "The fault campaign"): a synthetic
# engaged drive through the firmware's own cycle (app::FwCycle) on a queue bus and a simulated clock, one fault class
# per run, and the per-class result rows. Host-only: it allocates and throws.
add_library(latctl_faults STATIC src/campaign.cpp src/spec.cpp)
add_library(latctl::faults ALIAS latctl_faults)
target_include_directories(latctl_faults PUBLIC include)
target_link_libraries(latctl_faults
  PUBLIC latctl::fwhost latctl::hal
  PRIVATE latctl::dbc_latctl latctl::dbc_codec latctl::warnings)
