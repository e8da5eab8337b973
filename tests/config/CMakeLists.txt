# Tests of the config layer; each helper appends its own latctl_add_gtest block.

# [vehicle] / [lqr] bad-configuration classes.
latctl_add_gtest(latctl_vehicle_config_tests LABEL config
  SOURCES vehicle_config_test.cpp
  LIBS latctl::config)

# [controller] defaults and bad-value classes.
latctl_add_gtest(latctl_controller_config_tests LABEL config
  SOURCES controller_section_test.cpp
  LIBS latctl::config)

# The parameter declarations: docs tables, rule messages, core and reader agreeing, malformed declarations,
# params.json (the one the build writes: it depends on the latctl_params_json target).
latctl_add_gtest(latctl_param_decl_tests LABEL config
  SOURCES param_decl_test.cpp
  LIBS latctl::config)
add_dependencies(latctl_param_decl_tests latctl_params_json)

# The stage-and-rename facility for every output file, and the escaping of control characters in file text.
latctl_add_gtest(latctl_staged_files_tests LABEL config
  SOURCES staged_files_test.cpp
  LIBS latctl::config)

# FNV-1a 64 (firmware/hash), the hash the gain tables and the generated codec header store.
latctl_add_gtest(latctl_hash_tests LABEL config
  SOURCES fnv1a64_test.cpp
  LIBS latctl::hash)

# The one JSON writer of every machine-readable report.
latctl_add_gtest(latctl_json_writer_tests LABEL config
  SOURCES json_writer_test.cpp
  LIBS latctl::config)
