# libFuzzer harnesses, built only with -DLATCTL_FUZZ=ON and clang (-fsanitize=fuzzer,address,undefined):
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DLATCTL_FUZZ=ON
#   cmake --build build-fuzz --target <harness>
#   build-fuzz/bin/<harness> -max_total_time=60 tests/fuzz/corpus/<harness-corpus>
# Each harness compiles the sources it fuzzes itself, so they carry the coverage instrumentation.
# One latctl_add_fuzzer block per harness; each layer's helper appends its own.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LATCTL_FUZZ=ON needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
endif()

function(latctl_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;INCLUDES" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${F_INCLUDES})
  target_compile_options(${name} PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

# candump log lines (hal): parse_line never crashes, never yields a malformed frame, and format_line writes back a
# line that parses to the same frame.
latctl_add_fuzzer(fuzz_candump_line
  SOURCES candump_line_fuzz.cpp ${PROJECT_SOURCE_DIR}/hal/src/candump_line.cpp
    ${PROJECT_SOURCE_DIR}/hal/src/candump_format.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/hal/include)

# DBC parser (dbc): any bytes parse or throw DbcError; a parsed database is consistent, its messages decode and
# the code generator runs on it. Seeds: tests/fuzz/corpus/dbc_parser, dbc/latctl.dbc and the shared real DBCs.
set(LATCTL_FUZZ_DBC_SOURCES
  ${PROJECT_SOURCE_DIR}/dbc/src/lexer.cpp ${PROJECT_SOURCE_DIR}/dbc/src/parser.cpp
  ${PROJECT_SOURCE_DIR}/dbc/src/parser_meta.cpp ${PROJECT_SOURCE_DIR}/dbc/src/resolve.cpp
  ${PROJECT_SOURCE_DIR}/dbc/src/database.cpp ${PROJECT_SOURCE_DIR}/dbc/src/frame_decoder.cpp
  ${PROJECT_SOURCE_DIR}/dbc/src/text.cpp ${PROJECT_SOURCE_DIR}/dbc/src/codegen.cpp)
latctl_add_fuzzer(fuzz_dbc_parser
  SOURCES dbc_parser_fuzz.cpp ${LATCTL_FUZZ_DBC_SOURCES}
  INCLUDES ${PROJECT_SOURCE_DIR}/dbc/include)

# Codec engine (dbc) on arbitrary descriptors and payloads: bit-level inverse properties and no writes on failure.
latctl_add_fuzzer(fuzz_frame_decoder
  SOURCES frame_decoder_fuzz.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/dbc/include)

# The generated latctl.dbc decoders (dbc) on arbitrary payloads: decode -> encode -> decode is stable.
latctl_add_fuzzer(fuzz_latctl_decoders
  SOURCES latctl_decoders_fuzz.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/dbc/include ${CMAKE_BINARY_DIR}/generated)
add_dependencies(fuzz_latctl_decoders latctl_dbc_generate)
