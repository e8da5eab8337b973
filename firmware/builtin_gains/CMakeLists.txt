# latctl_builtin_gains: the gain table of LATCTL_DEFAULT_VEHICLE, generated at build time by
# `latctl-bootstrap gaingen --header` (the build machine's, cmake/HostTools.cmake) and compiled in as constexpr
# data, so the firmware always has a table even when no override file is given (or the override is rejected).
set(LATCTL_BUILTIN_GAINS_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/latctl/builtin_gains)
set(LATCTL_BUILTIN_GAINS_HEADER ${LATCTL_BUILTIN_GAINS_DIR}/table_data.hpp)
add_custom_command(
  OUTPUT ${LATCTL_BUILTIN_GAINS_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LATCTL_BUILTIN_GAINS_DIR}
  COMMAND ${LATCTL_BOOTSTRAP_COMMAND} gaingen --vehicle ${LATCTL_DEFAULT_VEHICLE}
          --header ${LATCTL_BUILTIN_GAINS_HEADER}
  DEPENDS ${LATCTL_BOOTSTRAP_DEPENDS} ${LATCTL_DEFAULT_VEHICLE}
  COMMENT "Generating the built-in gain table from ${LATCTL_DEFAULT_VEHICLE}"
  VERBATIM)

add_library(latctl_builtin_gains STATIC src/builtin_gains.cpp ${LATCTL_BUILTIN_GAINS_HEADER})
add_library(latctl::builtin_gains ALIAS latctl_builtin_gains)
target_include_directories(latctl_builtin_gains PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(latctl_builtin_gains PUBLIC latctl::core PRIVATE latctl::warnings)
target_compile_definitions(latctl_builtin_gains PRIVATE EIGEN_NO_MALLOC)
target_compile_options(latctl_builtin_gains PRIVATE -fno-exceptions)
