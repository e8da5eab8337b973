# latctl_core: the pure controller library. Depends on Eigen and the parameter declarations (firmware/params)
# only; no OS headers, no heap, no exceptions.
add_library(latctl_core STATIC
  src/model.cpp
  src/gain_table.cpp
  src/gain_table_blob.cpp
  src/gain_check.cpp
  src/crc32.cpp
  # the controller step and its stages, one per file; the LQR law behind the law seam (lateral_law.hpp)
  src/angle_loop.cpp
  src/centre_line.cpp
  src/command_limiter.cpp
  src/controller.cpp
  src/controller_params.cpp
  src/dead_reckoning.cpp
  src/feedforward.cpp
  src/input_validation.cpp
  src/lane_error.cpp
  src/lane_estimator.cpp
  src/lane_polynomial.cpp
  src/lane_track.cpp
  src/lqr_law.cpp
  src/odometry.cpp
  src/return_path.cpp
  src/steady_state.cpp
  src/steering_limits.cpp
  src/supervisor.cpp
  src/torque_loop.cpp
)
add_library(latctl::core ALIAS latctl_core)
target_include_directories(latctl_core PUBLIC include)
target_link_libraries(latctl_core PUBLIC Eigen3::Eigen latctl::params PRIVATE latctl::warnings)
# EIGEN_NO_MALLOC turns any Eigen heap allocation inside the core into an assertion failure.
target_compile_definitions(latctl_core PRIVATE EIGEN_NO_MALLOC)
target_compile_options(latctl_core PRIVATE -fno-exceptions)
# Under the sanitizers (the dev preset) the core is built with -O1, as ASan's documentation advises: at -O0 every
# Eigen expression is a chain of uninlined calls. The property test's 2 million steps through the Kalman estimator
# took over 15 minutes at -O0 and 9 at -O1 (10 s in release). ASan and UBSan check -O1 code as fully as -O0 code.
if(LATCTL_SANITIZE)
  target_compile_options(latctl_core PRIVATE -O1)
endif()
