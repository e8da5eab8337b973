# dbc: the wire format. latctl_dbc_codec is the allocation-free engine (header-only: descriptors, pack/unpack,
# E2E, lane convention) used in the 100 Hz cycle; latctl_dbc is the run-time DBC parser, model and code
# generator used by tools and at start-up (allocates, throws DbcError); latctl_dbc_latctl is the generated
# constexpr interface of dbc/latctl.dbc.
add_library(latctl_dbc_codec INTERFACE)
add_library(latctl::dbc_codec ALIAS latctl_dbc_codec)
target_include_directories(latctl_dbc_codec INTERFACE include)

add_library(latctl_dbc STATIC
  src/lexer.cpp
  src/parser.cpp
  src/parser_meta.cpp
  src/resolve.cpp
  src/database.cpp
  src/frame_decoder.cpp
  src/text.cpp
  src/codegen.cpp
)
add_library(latctl::dbc ALIAS latctl_dbc)
target_include_directories(latctl_dbc PUBLIC include)
target_link_libraries(latctl_dbc PUBLIC latctl::dbc_codec PRIVATE latctl::warnings)

# The controller's CAN interface, generated at build time from the DBC by the bootstrap CLI (the same parser
# that reads foreign DBCs at run time; a host build of it when cross-compiling, cmake/HostTools.cmake), so the
# tables can never drift from dbc/latctl.dbc.
set(LATCTL_DBC_FILE ${CMAKE_CURRENT_SOURCE_DIR}/latctl.dbc CACHE INTERNAL "the controller's DBC")
set(LATCTL_DBC_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
set(LATCTL_DBC_GENERATED_HEADER ${LATCTL_DBC_GENERATED_DIR}/latctl/dbc/latctl_messages.hpp)
add_custom_command(
  OUTPUT ${LATCTL_DBC_GENERATED_HEADER}
  COMMAND ${LATCTL_BOOTSTRAP_COMMAND} dbc codegen --strict --dbc ${LATCTL_DBC_FILE} --out ${LATCTL_DBC_GENERATED_HEADER}
          --namespace latctl::dbc::latctl_if --node LATCTL
  DEPENDS ${LATCTL_BOOTSTRAP_DEPENDS} ${LATCTL_DBC_FILE}
  COMMENT "Generating latctl/dbc/latctl_messages.hpp from dbc/latctl.dbc"
  VERBATIM)
add_custom_target(latctl_dbc_generate DEPENDS ${LATCTL_DBC_GENERATED_HEADER})

add_library(latctl_dbc_latctl INTERFACE)
add_library(latctl::dbc_latctl ALIAS latctl_dbc_latctl)
target_include_directories(latctl_dbc_latctl INTERFACE ${LATCTL_DBC_GENERATED_DIR})
target_link_libraries(latctl_dbc_latctl INTERFACE latctl::dbc_codec)
# Interface libraries pass their dependencies on to every target that links them.
add_dependencies(latctl_dbc_latctl latctl_dbc_generate)
