# The core library: loader, decision engine, metrics, replay.
add_subdirectory(dds)

add_library(confgate_runtime SHARED
  src/calibration.cpp
  src/csv.cpp
  src/decision_engine.cpp
  src/dut_import.cpp
  src/escalation.cpp
  src/eval_report.cpp
  src/evaluation.cpp
  src/experiment.cpp
  src/gate_builder.cpp
  src/gate_core.cpp
  src/gate_config.cpp
  src/loader.cpp
  src/manifest.cpp
  src/metrics.cpp
  src/output_file.cpp
  src/parameter_input.cpp
  src/paths.cpp
  src/predictor_runner.cpp
  src/replay.cpp
  src/replay_input.cpp
  src/sample_validation.cpp)
add_library(confgate::runtime ALIAS confgate_runtime)
set_target_properties(confgate_runtime PROPERTIES EXPORT_NAME runtime VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(confgate_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(confgate_runtime
  PUBLIC confgate_sdk
  PRIVATE Threads::Threads yaml-cpp tinyxml2::tinyxml2 ${CMAKE_DL_LIBS})
file(RELATIVE_PATH CONFGATE_LIB_TO_DATA ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/confgate)
target_compile_definitions(confgate_runtime PRIVATE
  CONFGATE_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/confgate/plugins"
  CONFGATE_LIB_TO_DATA="${CONFGATE_LIB_TO_DATA}")
confgate_set_warnings(confgate_runtime)

add_subdirectory(node)

add_executable(confgate
  cli/main.cpp
  cli/plugins_command.cpp
  cli/bench_command.cpp
  cli/dataset_command.cpp
  cli/demo_command.cpp
  cli/eval_command.cpp
  cli/node_command.cpp
  cli/predict_command.cpp
  cli/replay_command.cpp
  cli/security_command.cpp
  cli/sim_command.cpp
  cli/train_command.cpp)
target_include_directories(confgate PRIVATE render)
target_link_libraries(confgate PRIVATE confgate_runtime confgate_node confgate_ann_model CLI11::CLI11 ${CMAKE_DL_LIBS})

# PNG rendering for `confgate sim --render`, dlopen()ed on demand so the CLI
# itself does not load OpenCV's image codecs (a third of its start-up time).
add_library(confgate_render MODULE render/frame_renderer.cpp)
set_target_properties(confgate_render PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
target_link_libraries(confgate_render PRIVATE confgate_sdk opencv_core opencv_imgproc opencv_imgcodecs)
confgate_set_warnings(confgate_render)
add_dependencies(confgate confgate_render)
install(TARGETS confgate_render LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
target_compile_definitions(confgate PRIVATE CONFGATE_VERSION="${PROJECT_VERSION}")
confgate_set_warnings(confgate)
# Plugins are loaded at run time, but building the CLI should build them too.
add_dependencies(confgate ${CONFGATE_BUILTIN_PLUGINS})

install(TARGETS confgate_runtime EXPORT confgateTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS confgate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/confgate DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The embedded default dataset, produced by the build itself: a fixed-seed
# simulated tour (12,000 frames at 30 Hz), the `ann` predictor trained on its
# first half (calibration part), and the sequence with that predictor's
# theta_hat. Same seed and compiler, same bytes.
set(CONFGATE_DATA_DIR ${PROJECT_BINARY_DIR}/share/confgate)
set(CONFGATE_DEFAULT_SEED 2026)
add_custom_command(
  OUTPUT ${CONFGATE_DATA_DIR}/datasets/default.csv ${CONFGATE_DATA_DIR}/models/default_ann.yml
         ${CONFGATE_DATA_DIR}/datasets/default_features.csv
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CONFGATE_DATA_DIR}/datasets ${CONFGATE_DATA_DIR}/models
  COMMAND confgate sim --scenario tour --frames 12000 --seed ${CONFGATE_DEFAULT_SEED}
          --out ${CONFGATE_DATA_DIR}/datasets/default_features.csv --quiet
  COMMAND confgate train ${CONFGATE_DATA_DIR}/datasets/default_features.csv --calibration-fraction 0.5
          --out ${CONFGATE_DATA_DIR}/models/default_ann.yml
  COMMAND confgate predict ${CONFGATE_DATA_DIR}/datasets/default_features.csv --predictor ann
          --model ${CONFGATE_DATA_DIR}/models/default_ann.yml --out ${CONFGATE_DATA_DIR}/datasets/default.csv --quiet
  DEPENDS confgate ${CONFGATE_BUILTIN_PLUGINS}
  COMMENT "Generating the embedded default dataset (simulate, train the ANN, predict)"
  VERBATIM)
add_custom_target(confgate_default_dataset ALL
  DEPENDS ${CONFGATE_DATA_DIR}/datasets/default.csv ${CONFGATE_DATA_DIR}/models/default_ann.yml)
# The figure script goes where the runtime finds it (share/confgate/scripts).
configure_file(${PROJECT_SOURCE_DIR}/scripts/plot_eval.py ${CONFGATE_DATA_DIR}/scripts/plot_eval.py COPYONLY)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/dds/profiles/confgate_profiles.xml ${CONFGATE_DATA_DIR}/dds/confgate_profiles.xml COPYONLY)
install(DIRECTORY ${CONFGATE_DATA_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/confgate)
