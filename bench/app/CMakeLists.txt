# Firmware benchmarks (docs/firmware.md). Measure only; nothing here asserts timing.
# bench_app_replay: replay throughput (frames/s) on the RAV4 trace beside python-can's CanutilsLogReader parsing
#   the same file in the same run (the HAL's reference script), ratio printed at the end.
# bench_app_cycle: one full firmware cycle (drain a typical cycle's frames from the memory bus, RX checks, step,
#   encode, send): Google Benchmark, then 10^6 individually timed cycles with median / p99 / p99.99 / max.
add_executable(bench_app_replay replay_bench.cpp)
target_include_directories(bench_app_replay PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_app_replay PRIVATE latctl::fwhost benchmark::benchmark latctl::test_warnings)
target_compile_definitions(bench_app_replay PRIVATE
  LATCTL_BENCH_PYTHON="${LATCTL_PYTHON}"
  LATCTL_BENCH_PY_SCRIPT="${PROJECT_SOURCE_DIR}/bench/hal/python_canutils_parse.py"
  LATCTL_BENCH_CAN_DATA="${LATCTL_CAN_DATA_DEFAULT}"
  LATCTL_BENCH_FW_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/latctl-fw.toml")

add_executable(bench_app_cycle cycle_bench.cpp)
target_include_directories(bench_app_cycle PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_app_cycle PRIVATE latctl::fwhost benchmark::benchmark latctl::test_warnings)
target_compile_definitions(bench_app_cycle PRIVATE
  LATCTL_BENCH_FW_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/latctl-fw.toml")
