# The paper's evaluation protocol for any gate composition: experiment
# configs, calibration, the Monte Carlo sweeps, reports and figures.
add_library(confgate_evaluation STATIC
  src/ann_training.cpp
  src/calibration.cpp
  src/closed_loop.cpp
  src/data_source.cpp
  src/dut_headings.cpp
  src/eval_report.cpp
  src/evaluation.cpp
  src/failure_models.cpp
  src/experiment.cpp
  src/source_comparison.cpp
  src/training_record.cpp)
set_target_properties(confgate_evaluation PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(confgate_evaluation
  PUBLIC confgate_io confgate_ann_model Eigen3::Eigen
  PRIVATE confgate_yaml_support confgate_vision nlohmann_json::nlohmann_json Threads::Threads opencv_core)
confgate_set_warnings(confgate_evaluation)
