# Tests mirror the source folders; each subfolder owns its test binaries.
include(Testing)

# Where the real CAN data lives: $LATCTL_CAN_DATA at configure time, else ../shared/data/can beside the repo.
if(DEFINED ENV{LATCTL_CAN_DATA})
  set(LATCTL_CAN_DATA_DIR "$ENV{LATCTL_CAN_DATA}")
else()
  get_filename_component(LATCTL_CAN_DATA_DIR "${LATCTL_CAN_DATA_DEFAULT}" ABSOLUTE)
endif()

# Tests that start project binaries start them through the emulator in a cross build (support/test_paths.hpp), by
# its absolute path: posix_spawn does not search PATH.
set(LATCTL_TEST_EMULATOR "")
if(CMAKE_CROSSCOMPILING)
  if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
    message(FATAL_ERROR "cross build with tests but no CMAKE_CROSSCOMPILING_EMULATOR (qemu-user-static) to run them")
  endif()
  set(_latctl_emulator ${CMAKE_CROSSCOMPILING_EMULATOR})
  list(POP_FRONT _latctl_emulator _latctl_emulator_program)
  find_program(LATCTL_EMULATOR_PATH "${_latctl_emulator_program}")
  if(NOT LATCTL_EMULATOR_PATH)
    message(FATAL_ERROR "the emulator '${_latctl_emulator_program}' is not installed (Debian qemu-user-static)")
  endif()
  string(JOIN " " LATCTL_TEST_EMULATOR "${LATCTL_EMULATOR_PATH}" ${_latctl_emulator})
  # The emulated binaries load the target's libc from its multiarch directories (cmake/toolchains/*.cmake).
  if(CMAKE_LIBRARY_ARCHITECTURE STREQUAL "aarch64-linux-gnu" AND NOT EXISTS /lib/ld-linux-aarch64.so.1)
    message(FATAL_ERROR "/lib/ld-linux-aarch64.so.1 is missing: the aarch64 tests need libc6:arm64 and "
                        "libstdc++6:arm64 (dpkg --add-architecture arm64; apt-get install libc6:arm64 libstdc++6:arm64)")
  endif()
endif()

add_library(latctl_test_support STATIC support/test_paths.cpp support/limits_golden.cpp)
add_library(latctl::test_support ALIAS latctl_test_support)
target_include_directories(latctl_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(latctl_test_support PRIVATE
  LATCTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LATCTL_CAN_DATA_FALLBACK="${LATCTL_CAN_DATA_DIR}"
  LATCTL_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" LATCTL_PYTHON="${LATCTL_PYTHON}"
  LATCTL_TEST_EMULATOR="${LATCTL_TEST_EMULATOR}")

# LATCTL_TEST_LAYERS picks the suites to configure: the aarch64 preset builds the firmware-side ones only (the
# tools' suites are host work: SciPy cross-checks, the scenario suite).
set(LATCTL_TEST_LAYERS "core;config;dbc;hal;tools;app;deploy" CACHE STRING
    "Test folders to configure (subset of the default)")
foreach(layer core config dbc hal tools app deploy)
  if(layer IN_LIST LATCTL_TEST_LAYERS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()

# Cross build: the same answers as the build machine's own build (cross/CMakeLists.txt).
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(cross)
endif()

# libFuzzer harnesses: only with -DLATCTL_FUZZ=ON and clang (see fuzz/CMakeLists.txt).
if(LATCTL_FUZZ)
  add_subdirectory(fuzz)
endif()
