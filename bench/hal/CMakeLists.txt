# hal benchmarks. bench_hal_candump: candump parse throughput on the RAV4 log against python-can's
# CanutilsLogReader on the same file, in the same run, with the ratio printed at the end.
add_executable(bench_hal_candump candump_bench.cpp)
target_include_directories(bench_hal_candump PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_hal_candump PRIVATE latctl::hal benchmark::benchmark latctl::test_warnings)
target_compile_definitions(bench_hal_candump PRIVATE
  LATCTL_BENCH_PYTHON="${LATCTL_PYTHON}"
  LATCTL_BENCH_PY_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/python_canutils_parse.py"
  LATCTL_BENCH_CAN_DATA="${LATCTL_CAN_DATA_DEFAULT}")
