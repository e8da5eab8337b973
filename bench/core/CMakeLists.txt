# Controller step benchmarks (docs/controller.md, "Cost of a step").
# bench_controller_step: Google Benchmark of step() (active, lane-lost hold, passive) beside the Apollo-style online
#   Riccati solve, ratios printed at the end.
# bench_controller_latency: 10^6 individually timed steps, median / p99 / p99.99 / max in ns.
add_executable(bench_controller_step controller_step_bench.cpp)
target_link_libraries(bench_controller_step PRIVATE latctl::core benchmark::benchmark latctl::test_warnings)
if(TARGET latctl::lqr)
  target_link_libraries(bench_controller_step PRIVATE latctl::lqr latctl::config)
  target_compile_definitions(bench_controller_step PRIVATE LATCTL_BENCH_HAVE_LQR
    LATCTL_BENCH_VEHICLE="${LATCTL_DEFAULT_VEHICLE}")
endif()

add_executable(bench_controller_latency step_latency.cpp)
target_link_libraries(bench_controller_latency PRIVATE latctl::core latctl::test_warnings)
