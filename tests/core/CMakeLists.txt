# Tests of the core layer; each helper appends its own latctl_add_gtest block.

# Controller step: one test file per stage, the LQR law and the law seam, plus the step end to end.
latctl_add_gtest(latctl_controller_unit_tests LABEL core
  SOURCES angle_test.cpp lane_polynomial_test.cpp centre_line_test.cpp odometry_test.cpp dead_reckoning_test.cpp
          lane_error_test.cpp feedforward_test.cpp steering_chain_test.cpp input_validation_test.cpp
          supervisor_test.cpp controller_test.cpp return_path_test.cpp property_test.cpp lqr_law_test.cpp
          law_seam_test.cpp wire_quantum_test.cpp lane_estimator_test.cpp
  LIBS latctl::core)
# Cross-built tests run under qemu-user: the property test takes its shorter run there (property_test.cpp).
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(latctl_controller_unit_tests PRIVATE LATCTL_TEST_EMULATED=1)
endif()

# Model and gain table: error model vs single-track physics, GainTable, binary format, allocations.
latctl_add_gtest(latctl_gain_table_tests LABEL core
  SOURCES model_test.cpp gain_table_test.cpp gain_table_blob_test.cpp
  LIBS latctl::core)
latctl_add_gtest(latctl_gain_table_alloc_tests LABEL core
  SOURCES gain_table_alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::core)

# The firmware's steering limits and the property test's closed form against the golden table (tests/data).
latctl_add_gtest(latctl_limits_golden_core_tests LABEL core
  SOURCES steering_limits_golden_test.cpp
  LIBS latctl::core latctl::config)

# Controller closed loop on the linear error model, with the real LQR gain tables (needs the offline LQR library).
if(TARGET latctl::lqr)
  latctl_add_gtest(latctl_controller_closed_loop_tests LABEL core
    SOURCES closed_loop_test.cpp
    LIBS latctl::core latctl::config latctl::lqr)
  # The start-up check of a gain table against the vehicle model, on generated and corrupted tables.
  latctl_add_gtest(latctl_gain_check_tests LABEL core
    SOURCES gain_check_test.cpp
    LIBS latctl::core latctl::config latctl::lqr)
endif()

# Controller step allocates nothing after configure() (its own binary: the allocation counter replaces malloc and
# operator new).
latctl_add_gtest(latctl_controller_alloc_tests LABEL core
  SOURCES controller_alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::core)
