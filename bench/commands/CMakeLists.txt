# confgate-bench: DDS latency, fleet, security and replay measurements (not part of
# the product CLI). Needs no Google Benchmark, so it is always built: the
# bench tests run it.
add_executable(confgate-bench main.cpp bench_processes.cpp dds_bench.cpp fleet_bench.cpp minimal_ping_pong.cpp replay_bench.cpp)
target_link_libraries(confgate-bench PRIVATE confgate_node confgate_dds CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(confgate-bench PRIVATE CONFGATE_VERSION="${PROJECT_VERSION}")
confgate_set_warnings(confgate-bench)
add_dependencies(confgate-bench confgate)
install(TARGETS confgate-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
