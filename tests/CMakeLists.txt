find_package(GTest REQUIRED)
# Debian's interpreter: the one that has python3-onnx and python3-numpy.
find_program(CONFGATE_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
include(GoogleTest)
# The team's shared folder (paper, real data) sits beside the checkout.
set(CONFGATE_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared CACHE PATH "shared/ folder with datasets/dut")

add_subdirectory(fixtures)

# Tests that start DDS processes run side by side (ctest -j) and beside other
# DDS processes: each gets a block of domain ids of its own, first:count in
# CONFGATE_TEST_DOMAINS (tests/node_processes.py: test_domain()), and within
# it the process id picks one. Blocks (Fast DDS 2.9 takes 0-232):
#   0-9 faults.respawn, 10-57 security.dds_security, 60-79 faults.kill,
#   80-99 faults.plugin_isolation, 100-119 cli.node, 120-139 interop.cyclone_peer,
#   140-159 io.mcap_reference, 160-169 faults.lossy_link, 170-209 the DDS
#   gtests (endpoints 170-179, participant 180-189, impaired link 190-199,
#   XCDR2 samples 200-209; in the code), 210-231 bench.dds_commands;
#   net.netns_veth uses 7 inside network namespaces of its own.
# COST is the test's seconds on the 2-core machine, so the longest start first.
function(confgate_process_test name domains cost)
  set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT "CONFGATE_TEST_DOMAINS=${domains}")
  set_tests_properties(${name} PROPERTIES COST ${cost})
endfunction()

# One binary for the unit tests; files mirror the source tree.
add_executable(confgate_unit_tests
  plugins/predictors/test_ann_model.cpp
  plugins/predictors/test_track_predictors.cpp
  plugins/sdk/test_angles.cpp
  plugins/sources/test_yolo_decoder.cpp
  plugins/dnn_load/test_bounded_load.cpp
  plugins/vision/test_camera_model.cpp
  plugins/vision/test_simulator.cpp
  proxies/test_area_proxy.cpp
  proxies/test_innovation_proxy.cpp
  proxies/test_score_proxy.cpp
  proxies/test_stability_proxy.cpp
  proxies/test_uncertainty_and_speed_proxies.cpp
  policies/test_blend_hold.cpp
  policies/test_freeze_hold.cpp
  policies/test_low_pass_hold.cpp
  policies/test_median_hold.cpp
  policies/test_rate_limit_hold.cpp
  core/test_decision_engine.cpp
  core/test_escalation.cpp
  core/test_config_table.cpp
  core/test_gate_config.cpp
  core/test_gate_core.cpp
  core/test_loader.cpp
  core/test_manifest.cpp
  core/test_metrics.cpp
  core/test_parameter_input.cpp
  core/test_sample_validation.cpp
  core/test_stamp.cpp
  core/test_text.cpp
  io/test_csv.cpp
  io/test_detections_csv.cpp
  io/test_mcap.cpp
  io/test_output_file.cpp
  io/test_replay.cpp
  io/test_replay_input.cpp
  presets/test_paper_gate.cpp
  evaluation/test_ann_training.cpp
  evaluation/test_calibration.cpp
  evaluation/test_data_source.cpp
  evaluation/test_failure_models.cpp
  evaluation/test_eval_report.cpp
  evaluation/test_experiment.cpp
  evaluation/test_normal_sampler.cpp
  evaluation/test_risk_validity.cpp
  evaluation/test_source_comparison.cpp
  evaluation/test_statistics.cpp
  evaluation/test_training_record.cpp
  evaluation/test_vehicle_model.cpp
  evaluation/test_following_uav.cpp)
configure_file(test_paths.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cpp @ONLY)
target_sources(confgate_unit_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cpp)
target_include_directories(confgate_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(confgate_unit_tests PRIVATE confgate_evaluation confgate_yaml_support nlohmann_json::nlohmann_json confgate_vision confgate_ann_model confgate_ground_track confgate_yolo_decoder confgate_dnn_load GTest::gmock GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
confgate_set_warnings(confgate_unit_tests)
add_dependencies(confgate_unit_tests ${CONFGATE_FIXTURE_TARGETS} ${CONFGATE_BUILTIN_PLUGINS})
gtest_discover_tests(confgate_unit_tests DISCOVERY_TIMEOUT 30)

# The DDS layer: keystore documents, security properties, the impaired link.
add_executable(confgate_dds_tests
  dds/test_diagnostics.cpp
  dds/test_endpoints.cpp
  dds/test_participant.cpp
  dds/test_ros_graph.cpp
  dds/test_impaired_transport.cpp
  dds/test_keystore.cpp
  dds/test_security.cpp
  node/test_vision_input.cpp
  node/test_bag_input.cpp
  node/test_recorder.cpp
  node/test_node_config.cpp
  node/test_worker_pool.cpp)
target_link_libraries(confgate_dds_tests PRIVATE confgate_dds confgate_node GTest::gtest GTest::gtest_main)
target_include_directories(confgate_dds_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
confgate_set_warnings(confgate_dds_tests)
# Fast DDS 2.9 itself deletes its StatisticsReaderImpl through a base of
# another size (new-delete-type-mismatch inside libfastrtps, not confgate):
# under ASan only that check is off, for the tests that delete DDS readers.
set(CONFGATE_DDS_TEST_ENV "")
if(CONFGATE_SANITIZE)
  set(CONFGATE_DDS_TEST_ENV "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:new_delete_type_mismatch=0")
endif()
# One at a time among themselves (a family shares its domain ids), beside anything else.
gtest_discover_tests(confgate_dds_tests DISCOVERY_TIMEOUT 30 PROPERTIES RESOURCE_LOCK confgate_dds_gtests
                     ENVIRONMENT "${CONFGATE_DDS_TEST_ENV}")

# The CLI end to end, and the replay against an independent Python reference.
add_test(NAME cli.replay
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_replay_cli.py
          $<TARGET_FILE:confgate> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.replay_matches_reference
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reference/test_against_reference.py
          $<TARGET_FILE:confgate> ${PROJECT_SOURCE_DIR}/examples/data/sample_sequence.csv)
add_test(NAME cli.plugins
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_plugins_cli.py $<TARGET_FILE:confgate>)
add_test(NAME cli.command_modules
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_command_modules_cli.py $<TARGET_FILE:confgate>
          ${PROJECT_SOURCE_DIR}/examples/data/sample_sequence.csv)

add_test(NAME cli.sim
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_sim_cli.py $<TARGET_FILE:confgate>)
set_tests_properties(cli.sim PROPERTIES TIMEOUT 300)
add_test(NAME cli.dataset_import_dut
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_dataset_cli.py $<TARGET_FILE:confgate>
          ${CONFGATE_SHARED_DIR}/datasets/dut)
add_test(NAME cli.eval
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_eval_cli.py $<TARGET_FILE:confgate>)
set_tests_properties(cli.eval PROPERTIES TIMEOUT 600 COST 30)
# tests/data/eval_golden holds the bytes of a plain Release build.
if(NOT CONFGATE_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  set_property(TEST cli.eval APPEND PROPERTY ENVIRONMENT CONFGATE_EVAL_GOLDEN=1)
endif()
add_test(NAME cli.eval_sources
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_eval_sources_cli.py $<TARGET_FILE:confgate>
          ${CONFGATE_SHARED_DIR}/datasets/dut)
set_tests_properties(cli.eval_sources PROPERTIES TIMEOUT 900 COST 23)
add_test(NAME cli.node
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_node_cli.py $<TARGET_FILE:confgate>)
set_tests_properties(cli.node PROPERTIES TIMEOUT 300)
confgate_process_test(cli.node 100:20 46)
add_test(NAME plugins.onnx_predictor
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plugins/predictors/test_onnx_predictor.py $<TARGET_FILE:confgate>)
# The ONNX detector source against hand-worked boxes (tiny graphs built with python3-onnx).
add_test(NAME plugins.dnn_detector
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plugins/sources/test_dnn_detector.py $<TARGET_FILE:confgate>)
# Under AddressSanitizer ONNX models load in process (a forked child can
# deadlock in the sanitizer's allocator): the tests of the bounded load skip.
if(CONFGATE_SANITIZE)
  set_property(TEST plugins.onnx_predictor plugins.dnn_detector APPEND PROPERTY ENVIRONMENT CONFGATE_SANITIZED=1)
endif()

# MCAP against the reference implementation (@mcap/core, installed from npm).
add_test(NAME io.mcap_reference
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/io/test_mcap_interop.py $<TARGET_FILE:confgate>
          ${CMAKE_CURRENT_SOURCE_DIR}/io/mcap_js ${CMAKE_CURRENT_BINARY_DIR}/mcap_js)
set_tests_properties(io.mcap_reference PROPERTIES TIMEOUT 900 ENVIRONMENT "${CONFGATE_DDS_TEST_ENV}")
confgate_process_test(io.mcap_reference 140:20 17)

add_test(NAME idl.msg_in_step
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/idl/test_msg_idl_in_step.py ${PROJECT_SOURCE_DIR})

# An independent DDS peer: Cyclone DDS, types from the same IDL with ROS 2's
# type names (idl/: confgate_msgs_cyclone), compiled by Cyclone's idlc.
set(ros_gen ${CMAKE_CURRENT_BINARY_DIR}/interop/gen)
# The appendable variants (idl/: idlc -x appendable) for a peer whose types are appendable.
set(ros_gen_appendable ${CONFGATE_CYCLONE_GEN_APPENDABLE})
set(peer_sources_appendable ${CONFGATE_CYCLONE_SOURCES_APPENDABLE})
set_source_files_properties(${peer_sources_appendable} PROPERTIES GENERATED TRUE)
add_executable(confgate_cyclone_peer interop/cyclone_peer.c)
target_include_directories(confgate_cyclone_peer PRIVATE ${CONFGATE_CYCLONE_GEN})
target_link_libraries(confgate_cyclone_peer PRIVATE confgate_msgs_cyclone m)
add_executable(confgate_cyclone_peer_appendable interop/cyclone_peer.c ${peer_sources_appendable})
target_include_directories(confgate_cyclone_peer_appendable PRIVATE ${ros_gen_appendable})
target_link_libraries(confgate_cyclone_peer_appendable PRIVATE CycloneDDS::ddsc m)
add_executable(confgate_cyclone_listener interop/cyclone_listener.c)
target_include_directories(confgate_cyclone_listener PRIVATE ${CONFGATE_CYCLONE_GEN})
target_link_libraries(confgate_cyclone_listener PRIVATE confgate_msgs_cyclone m)
add_executable(confgate_cyclone_listener_appendable interop/cyclone_listener.c ${peer_sources_appendable})
target_include_directories(confgate_cyclone_listener_appendable PRIVATE ${ros_gen_appendable})
target_link_libraries(confgate_cyclone_listener_appendable PRIVATE CycloneDDS::ddsc m)
add_dependencies(confgate_cyclone_listener_appendable confgate_msgs_cyclone_appendable_sources)
add_executable(confgate_cyclone_xcdr2_final interop/cyclone_xcdr2_samples.c)
target_include_directories(confgate_cyclone_xcdr2_final PRIVATE ${CONFGATE_CYCLONE_GEN})
target_link_libraries(confgate_cyclone_xcdr2_final PRIVATE confgate_msgs_cyclone m)
add_executable(confgate_cyclone_xcdr2_appendable interop/cyclone_xcdr2_samples.c ${peer_sources_appendable})
target_include_directories(confgate_cyclone_xcdr2_appendable PRIVATE ${ros_gen_appendable})
target_link_libraries(confgate_cyclone_xcdr2_appendable PRIVATE CycloneDDS::ddsc m)
# The appendable sources are generated in idl/ (a target of another folder
# must be waited for by name).
add_dependencies(confgate_cyclone_peer_appendable confgate_msgs_cyclone_appendable_sources)
add_dependencies(confgate_cyclone_xcdr2_appendable confgate_msgs_cyclone_appendable_sources)
# .msg definitions and XCDR2 reading, against Cyclone DDS's serializer.
add_executable(confgate_ros_tests ros/test_message_definition.cpp ros/test_xcdr.cpp)
target_link_libraries(confgate_ros_tests PRIVATE confgate_dds confgate_ros GTest::gtest GTest::gtest_main)
target_compile_definitions(confgate_ros_tests PRIVATE
  CONFGATE_CYCLONE_XCDR2_FINAL="$<TARGET_FILE:confgate_cyclone_xcdr2_final>"
  CONFGATE_CYCLONE_XCDR2_APPENDABLE="$<TARGET_FILE:confgate_cyclone_xcdr2_appendable>")
add_dependencies(confgate_ros_tests confgate_cyclone_xcdr2_final confgate_cyclone_xcdr2_appendable)
confgate_set_warnings(confgate_ros_tests)
gtest_discover_tests(confgate_ros_tests DISCOVERY_TIMEOUT 30)
# The ROS 2 graph as a ROS 2 tool reads it (rmw_dds_common, Iron+ GIDs).
add_custom_command(
  OUTPUT ${ros_gen}/rmw_dds_common.c ${ros_gen}/rmw_dds_common.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ros_gen}
  COMMAND ${IDLC} -o ${ros_gen} ${CMAKE_CURRENT_SOURCE_DIR}/interop/rmw_dds_common.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/interop/rmw_dds_common.idl
  COMMENT "idlc rmw_dds_common.idl"
  VERBATIM)
add_executable(confgate_cyclone_graph_reader interop/cyclone_graph_reader.c ${ros_gen}/rmw_dds_common.c)
target_include_directories(confgate_cyclone_graph_reader PRIVATE ${ros_gen})
target_link_libraries(confgate_cyclone_graph_reader PRIVATE CycloneDDS::ddsc)
add_executable(confgate_cyclone_commander interop/cyclone_commander.c)
target_include_directories(confgate_cyclone_commander PRIVATE ${CONFGATE_CYCLONE_GEN})
target_link_libraries(confgate_cyclone_commander PRIVATE confgate_msgs_cyclone m)
add_test(NAME interop.cyclone_peer
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/interop/test_cyclone_peer.py $<TARGET_FILE:confgate>
          $<TARGET_FILE:confgate_cyclone_peer> $<TARGET_FILE:confgate_cyclone_commander>
          $<TARGET_FILE:confgate_cyclone_peer_appendable> $<TARGET_FILE:confgate_cyclone_graph_reader>
          $<TARGET_FILE:confgate_cyclone_listener> $<TARGET_FILE:confgate_cyclone_listener_appendable>)
set_tests_properties(interop.cyclone_peer PROPERTIES TIMEOUT 400)
confgate_process_test(interop.cyclone_peer 120:20 180)

add_test(NAME bench.replay
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_replay_bench.py $<TARGET_FILE:confgate-bench>)
set_tests_properties(bench.replay PROPERTIES TIMEOUT 600)
add_test(NAME bench.dds_commands
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_dds_bench.py $<TARGET_FILE:confgate-bench>)
set_tests_properties(bench.dds_commands PROPERTIES TIMEOUT 300)
confgate_process_test(bench.dds_commands 210:22 44)
add_test(NAME faults.kill
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/faults/test_kill.py $<TARGET_FILE:confgate>)
set_tests_properties(faults.kill PROPERTIES TIMEOUT 180)
confgate_process_test(faults.kill 60:20 30)
add_test(NAME net.netns_veth
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/net/test_netns.py $<TARGET_FILE:confgate>)
set_tests_properties(net.netns_veth PROPERTIES TIMEOUT 120 COST 7)

# The out-of-tree example built against a temporary install prefix.
add_test(NAME examples.custom_proxy
  COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/custom_proxy_work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/test_custom_proxy.cmake)
set_tests_properties(examples.custom_proxy PROPERTIES TIMEOUT 300)
add_test(NAME faults.lossy_link
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/faults/test_lossy_link.py $<TARGET_FILE:confgate>)
set_tests_properties(faults.lossy_link PROPERTIES TIMEOUT 120)
confgate_process_test(faults.lossy_link 160:10 56)
add_test(NAME security.dds_security
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/security/test_dds_security.py $<TARGET_FILE:confgate>
          $<TARGET_FILE:confgate-bench>)
set_tests_properties(security.dds_security PROPERTIES TIMEOUT 240)
confgate_process_test(security.dds_security 10:48 44)
add_test(NAME faults.plugin_isolation
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/faults/test_plugin_isolation.py $<TARGET_FILE:confgate>
          ${CONFGATE_FIXTURE_DIR}/misbehaving)
set_tests_properties(faults.plugin_isolation PROPERTIES TIMEOUT 240 ENVIRONMENT "${CONFGATE_DDS_TEST_ENV}")
confgate_process_test(faults.plugin_isolation 80:20 37)
add_test(NAME faults.respawn
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/faults/test_respawn.py $<TARGET_FILE:confgate>
          ${CONFGATE_FIXTURE_DIR}/misbehaving)
set_tests_properties(faults.respawn PROPERTIES TIMEOUT 180 ENVIRONMENT "${CONFGATE_DDS_TEST_ENV}")
confgate_process_test(faults.respawn 0:10 12)

# The sources are formatted with the project's .clang-format.
# The documentation site builds in strict mode (every page in the nav, no link to a missing page).
find_program(CONFGATE_MKDOCS mkdocs)
if(CONFGATE_MKDOCS)
  add_test(NAME style.docs_site
    COMMAND ${CONFGATE_MKDOCS} build --strict --quiet -f ${PROJECT_SOURCE_DIR}/mkdocs.yml
            -d ${CMAKE_CURRENT_BINARY_DIR}/docs_site)
endif()
# Every sample output in the docs is what the build prints (scripts/docs_samples.py).
add_test(NAME docs.samples
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_docs_samples.py $<TARGET_FILE_DIR:confgate>)
set_tests_properties(docs.samples PROPERTIES TIMEOUT 300)
# Every ```sh block in the docs runs (scripts/docs_commands.py) or says why it does not.
add_test(NAME docs.commands
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_docs_commands.py $<TARGET_FILE_DIR:confgate>)
set_tests_properties(docs.commands PROPERTIES TIMEOUT 300 COST 30)
# The core names no plugin class: the paper's composition is the preset's (runtime/presets).
add_test(NAME style.core_names_no_plugin
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/style/check_core_names_no_plugin.py
          ${PROJECT_SOURCE_DIR}/runtime/core)
# Namespaces match folders (confgate::core for runtime/core, and so on).
add_test(NAME style.namespaces_match_folders
  COMMAND ${CONFGATE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/style/check_namespaces_match_folders.py ${PROJECT_SOURCE_DIR})
add_test(NAME style.clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(style.clang_format PROPERTIES SKIP_RETURN_CODE 2 COST 20)
