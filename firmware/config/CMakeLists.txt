# latctl_config: reads the project's TOML files (vehicle, controller, firmware) into the core's SI structs.
# It sits beside the core (not in it) because it does I/O and throws; the app and the tools both use it.
add_library(latctl_config STATIC
  src/toml_section.cpp
  src/vehicle_file.cpp
  src/controller_section.cpp
  src/param_reader.cpp
  src/param_docs.cpp
  src/gain_identity.cpp
  src/gain_trust.cpp
  src/file_checks.cpp
  src/staged_files.cpp
  src/printable.cpp
  src/json_writer.cpp
)
add_library(latctl::config ALIAS latctl_config)
target_include_directories(latctl_config PUBLIC include)
target_link_libraries(latctl_config PUBLIC latctl::core tomlplusplus::tomlplusplus PRIVATE latctl::hash latctl::warnings)
