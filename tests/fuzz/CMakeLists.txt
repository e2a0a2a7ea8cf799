# libFuzzer targets (clang): configure with CONFGATE_FUZZ=ON and
# CONFGATE_SANITIZE=fuzzer-no-link,address,undefined; scripts/fuzz.sh does it.
foreach(target csv config manifest engine mcap xcdr)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE confgate_evaluation confgate_node)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_engine PRIVATE CONFGATE_FUZZ_PLUGIN_DIR="${CONFGATE_BUILD_PLUGIN_DIR}")
add_dependencies(fuzz_engine confgate_area_proxy confgate_stability_proxy confgate_score_proxy confgate_innovation_proxy
                 confgate_freeze_hold confgate_blend_hold confgate_shaping_policies)
