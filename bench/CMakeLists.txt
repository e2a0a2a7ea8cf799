find_package(benchmark REQUIRED)
add_executable(confgate_bench_decision bench_decision.cpp)
target_link_libraries(confgate_bench_decision PRIVATE confgate_core confgate_presets benchmark::benchmark)
target_compile_definitions(confgate_bench_decision PRIVATE CONFGATE_BENCH_PLUGIN_DIR="${CONFGATE_BUILD_PLUGIN_DIR}")
confgate_set_warnings(confgate_bench_decision)
add_dependencies(confgate_bench_decision confgate_area_proxy confgate_stability_proxy confgate_freeze_hold confgate_blend_hold)

add_executable(confgate_bench_sim bench_sim.cpp)
target_link_libraries(confgate_bench_sim PRIVATE confgate_vision benchmark::benchmark)
confgate_set_warnings(confgate_bench_sim)

if(CONFGATE_BUILD_TESTS)
  # Smoke: the three loops agree bit for bit and the ratios print (not a timed test).
  add_test(NAME bench.decision
    COMMAND confgate_bench_decision --benchmark_repetitions=2 --benchmark_min_time=0.01)
  set_tests_properties(bench.decision PROPERTIES TIMEOUT 120
    PASS_REGULAR_EXPRESSION "BM_DecisionEngineFrameByFrame +[0-9.]+x.*BM_DecisionEngineThroughPlugins +[0-9.]+x")
endif()
