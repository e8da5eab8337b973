# Tests mirror the source folders; each subfolder owns its test binaries.
include(Testing)

# Where the real CAN data lives: $LATCTL_CAN_DATA at configure time, else ../shared/data/can beside the repo.
if(DEFINED ENV{LATCTL_CAN_DATA})
  set(LATCTL_CAN_DATA_DIR "$ENV{LATCTL_CAN_DATA}")
else()
  get_filename_component(LATCTL_CAN_DATA_DIR "${LATCTL_CAN_DATA_DEFAULT}" ABSOLUTE)
endif()

add_library(latctl_test_support STATIC support/test_paths.cpp support/limits_golden.cpp)
add_library(latctl::test_support ALIAS latctl_test_support)
target_include_directories(latctl_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(latctl_test_support PRIVATE
  LATCTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LATCTL_CAN_DATA_FALLBACK="${LATCTL_CAN_DATA_DIR}"
  LATCTL_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" LATCTL_PYTHON="${LATCTL_PYTHON}")

foreach(layer core config dbc hal tools app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()

# libFuzzer harnesses: only with -DLATCTL_FUZZ=ON and clang (see fuzz/CMakeLists.txt).
if(LATCTL_FUZZ)
  add_subdirectory(fuzz)
endif()
