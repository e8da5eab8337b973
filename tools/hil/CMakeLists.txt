# latctl_hil: the HIL plant (docs/hil.md): tools/plant in real time on a real CAN bus against latctl-fw as a separate
# process. The frames, trace rows, metrics and summary layout are tools/sim's, so HIL and SIL runs compare
# column for column. Host-only: it allocates and throws.
add_library(latctl_hil STATIC
  src/realtime_plant.cpp
  src/hil_report.cpp
)
add_library(latctl::hil ALIAS latctl_hil)
target_include_directories(latctl_hil PUBLIC include)
target_link_libraries(latctl_hil
  PUBLIC latctl::sim latctl::plant latctl::hal
  PRIVATE latctl::dbc_latctl latctl::warnings)
