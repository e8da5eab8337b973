# latctl: lane-keeping lateral controller for an ECU-class Linux board.
# Top level only wires the layers together; each folder owns its targets.
cmake_minimum_required(VERSION 3.25)
project(latctl VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LATCTL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LATCTL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LATCTL_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(LATCTL_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(Warnings)
include(FloatingPoint)
include(Sanitizers)
include(Hardening)
include(HostTools)
include(Version)

# Shared data (real DBCs, the RAV4 trace) is read in place, never copied.
set(LATCTL_CAN_DATA_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/can")
set(LATCTL_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian python with scipy/matplotlib")
set(LATCTL_DEFAULT_VEHICLE ${CMAKE_CURRENT_SOURCE_DIR}/firmware/config/vehicles/lincoln_mkz.toml
    CACHE FILEPATH "Vehicle whose gain table is compiled into the firmware")

add_subdirectory(firmware)
add_subdirectory(dbc)
add_subdirectory(hal)
add_subdirectory(tools)
add_subdirectory(firmware/app)
add_subdirectory(deploy)

if(LATCTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LATCTL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
