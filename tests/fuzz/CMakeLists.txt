# libFuzzer targets (clang): configure with CONFGATE_FUZZ=ON and
# CONFGATE_SANITIZE=fuzzer-no-link,address,undefined; scripts/fuzz.sh does it.
foreach(target csv config manifest engine mcap xcdr onnx_output yolo_output)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE confgate_evaluation confgate_node)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_engine PRIVATE CONFGATE_FUZZ_PLUGIN_DIR="${CONFGATE_BUILD_PLUGIN_DIR}")
# The ONNX predictor's output contract (plugins/predictors/onnx/heading_output.hpp) under the paper's gate.
target_compile_definitions(fuzz_onnx_output PRIVATE CONFGATE_FUZZ_PLUGIN_DIR="${CONFGATE_BUILD_PLUGIN_DIR}")
target_include_directories(fuzz_onnx_output PRIVATE ${PROJECT_SOURCE_DIR}/plugins/predictors/onnx)
target_link_libraries(fuzz_onnx_output PRIVATE opencv_core)
add_dependencies(fuzz_onnx_output confgate_area_proxy confgate_stability_proxy confgate_blend_hold)
add_dependencies(fuzz_engine confgate_area_proxy confgate_stability_proxy confgate_score_proxy confgate_innovation_proxy
                 confgate_freeze_hold confgate_blend_hold confgate_shaping_policies)
# The YOLO detector's output decoding (plugins/sources/dnn/yolo_decoder.hpp).
target_link_libraries(fuzz_yolo_output PRIVATE confgate_yolo_decoder)
