# confgate-bench: DDS latency, fleet, security and replay measurements (not part of
# the product CLI). Needs no Google Benchmark, so it is always built: the
# bench tests run it.
add_executable(confgate-bench main.cpp bench_processes.cpp dds_bench.cpp fleet_bench.cpp minimal_ping_pong.cpp replay_bench.cpp)
target_link_libraries(confgate-bench PRIVATE confgate_node confgate_dds CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(confgate-bench PRIVATE CONFGATE_VERSION="${PROJECT_VERSION}")
confgate_set_warnings(confgate-bench)
add_dependencies(confgate-bench confgate)
# The fleet's default load generator: Cyclone DDS with rclcpp's stock QoS
# (cyclone_load.c says why), started by `confgate-bench fleet` from beside itself.
add_executable(confgate-bench-cyclone-load cyclone_load.c)
target_include_directories(confgate-bench-cyclone-load PRIVATE ${CONFGATE_CYCLONE_GEN})
target_link_libraries(confgate-bench-cyclone-load PRIVATE confgate_msgs_cyclone m)
target_compile_options(confgate-bench-cyclone-load PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
add_dependencies(confgate-bench confgate-bench-cyclone-load)
# OPTIONAL: a build of only what the tests need (the sanitizer tree) installs without them.
install(TARGETS confgate-bench confgate-bench-cyclone-load RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
