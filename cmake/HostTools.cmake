# The build-time code generator, latctl-bootstrap (it writes the latctl.dbc codec tables and the built-in gain table),
# must run on the build machine. In a native build that is the latctl-bootstrap target of this tree. In a cross build
# the tree's own latctl-bootstrap is a target binary, so the generator comes from a host build of this same source:
# an ExternalProject that configures LATCTL_HOST_BUILD_DIR for the build machine (no toolchain file, Release, no
# tests or benchmarks) and builds only latctl-bootstrap there, on every build (a no-op when it is up to date), so the
# generator can never be older than the sources it generates from.
#
# LATCTL_HOST_BUILD_DIR may name an existing native build tree of this source (e.g. build/ of the release preset): it
# is then built, not configured again, which saves compiling the generator twice.
#
# Sets, for the add_custom_command calls that generate sources:
#   LATCTL_BOOTSTRAP_COMMAND  the generator's path (a generator expression in a native build)
#   LATCTL_BOOTSTRAP_DEPENDS  what such a command must depend on (target and file)
if(NOT CMAKE_CROSSCOMPILING)
  set(LATCTL_BOOTSTRAP_COMMAND $<TARGET_FILE:latctl-bootstrap>)
  set(LATCTL_BOOTSTRAP_DEPENDS latctl-bootstrap)
  return()
endif()

set(LATCTL_HOST_BUILD_DIR "${CMAKE_BINARY_DIR}/host-tools" CACHE PATH
    "Native build tree that provides latctl-bootstrap to the cross build (configured here unless it already is)")
get_filename_component(_latctl_host_dir "${LATCTL_HOST_BUILD_DIR}" ABSOLUTE BASE_DIR "${CMAKE_BINARY_DIR}")
set(_latctl_host_bootstrap "${_latctl_host_dir}/bin/latctl-bootstrap")

# A tree configured from another source would generate from other sources: refuse it rather than build it.
set(_latctl_host_configure "")
if(EXISTS "${_latctl_host_dir}/CMakeCache.txt")
  file(STRINGS "${_latctl_host_dir}/CMakeCache.txt" _latctl_home REGEX "^CMAKE_HOME_DIRECTORY:INTERNAL=")
  string(REGEX REPLACE "^CMAKE_HOME_DIRECTORY:INTERNAL=" "" _latctl_home "${_latctl_home}")
  file(STRINGS "${_latctl_host_dir}/CMakeCache.txt" _latctl_host_cross REGEX "^CMAKE_TOOLCHAIN_FILE:")
  if(NOT _latctl_home STREQUAL PROJECT_SOURCE_DIR)
    message(FATAL_ERROR "LATCTL_HOST_BUILD_DIR=${_latctl_host_dir} was configured from '${_latctl_home}', "
                        "not from this source tree (${PROJECT_SOURCE_DIR})")
  endif()
  if(_latctl_host_cross)
    message(FATAL_ERROR "LATCTL_HOST_BUILD_DIR=${_latctl_host_dir} is a cross build (${_latctl_host_cross}); "
                        "the generator must be built for the build machine")
  endif()
  # A command that does nothing: an empty CONFIGURE_COMMAND "" vanishes when the list is expanded unquoted, and
  # ExternalProject would then configure the tree again with the arguments below (tests and benchmarks off).
  set(_latctl_host_configure CONFIGURE_COMMAND ${CMAKE_COMMAND} -E echo
      "latctl-bootstrap: using the existing host build ${_latctl_host_dir} as it is configured")
  message(STATUS "latctl-bootstrap: from the existing host build ${_latctl_host_dir}")
else()
  message(STATUS "latctl-bootstrap: host build in ${_latctl_host_dir} (ExternalProject)")
endif()

set(_latctl_host_args -DCMAKE_BUILD_TYPE=Release -DLATCTL_BUILD_TESTS=OFF -DLATCTL_BUILD_BENCH=OFF)
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND _latctl_host_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
endif()

include(ExternalProject)
ExternalProject_Add(latctl_host_tools
  SOURCE_DIR "${PROJECT_SOURCE_DIR}"
  BINARY_DIR "${_latctl_host_dir}"
  CMAKE_GENERATOR "${CMAKE_GENERATOR}"
  CMAKE_ARGS ${_latctl_host_args}
  ${_latctl_host_configure}
  BUILD_COMMAND ${CMAKE_COMMAND} --build "${_latctl_host_dir}" --target latctl-bootstrap
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS "${_latctl_host_bootstrap}"
  INSTALL_COMMAND ""
  USES_TERMINAL_BUILD ON)

set(LATCTL_BOOTSTRAP_COMMAND "${_latctl_host_bootstrap}")
set(LATCTL_BOOTSTRAP_DEPENDS latctl_host_tools "${_latctl_host_bootstrap}")
