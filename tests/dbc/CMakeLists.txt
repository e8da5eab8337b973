# Tests of the dbc layer; each helper appends its own latctl_add_gtest block.

latctl_add_gtest(dbc_codec_test LABEL dbc
  SOURCES codec_test.cpp e2e_test.cpp
  LIBS latctl::dbc_codec)

latctl_add_gtest(dbc_parser_test LABEL dbc
  SOURCES parser_files_test.cpp parser_errors_test.cpp parser_warnings_test.cpp
  LIBS latctl::dbc)

# Own binary: the allocation counter replaces malloc and operator new.
latctl_add_gtest(dbc_latctl_messages_test LABEL dbc
  SOURCES latctl_messages_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::dbc_latctl latctl::dbc latctl::hash)

# Runs the real `latctl` binary.
latctl_add_gtest(dbc_cli_test LABEL dbc
  SOURCES dbc_cli_test.cpp
  LIBS)
add_dependencies(dbc_cli_test latctl)
