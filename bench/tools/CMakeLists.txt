# Gain-table benchmarks. bench_gain_table: full table generation against a SciPy loop solving the same problem
# (R(v) schedule, discretisation, period; the K of both must agree before a ratio is printed), the per-cycle table
# lookup against an Apollo-style online Riccati solve, and the Apollo-style gain error; both sides run in the same
# process and the ratios are printed at the end.
add_executable(bench_gain_table gain_table_bench.cpp)
target_link_libraries(bench_gain_table PRIVATE latctl::lqr benchmark::benchmark latctl::test_warnings)
target_compile_definitions(bench_gain_table PRIVATE
  LATCTL_BENCH_PYTHON="${LATCTL_PYTHON}"
  LATCTL_BENCH_SCIPY_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scipy_gain_grid.py"
  LATCTL_BENCH_VEHICLE="${LATCTL_DEFAULT_VEHICLE}")
