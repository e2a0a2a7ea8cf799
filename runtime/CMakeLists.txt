# The runtime, one folder and library per layer, in dependency order:
#   core        plugin loading, parameters, decision engine, gate config
#               (installed with the SDK for find_package(confgate))
#   presets     the paper's composition as a shipped YAML preset -> core
#   io          CSV, replay, DUT import, output files        -> core
#   evaluation  the paper's protocol for any composition      -> io
#   ros         .msg definitions, XCDR2 reading (no DDS)
#   dds         the Fast DDS transport                        -> IDL types, ros
#   node        camera, gate and consumer stages over DDS     -> io, dds
#   cli         the `confgate` executable                     -> all of them
add_subdirectory(core)
add_subdirectory(presets)
add_subdirectory(io)
add_subdirectory(evaluation)
add_subdirectory(ros)
add_subdirectory(dds)
add_subdirectory(node)
add_subdirectory(cli)

# The embedded default dataset, produced by the build itself, as a clean
# protocol: the `ann` predictor is fitted on a training run of its own (a
# simulated tour, every scenario, seed CONFGATE_TRAINING_SEED), disjoint from
# the evaluation sequence (another tour, seed CONFGATE_DEFAULT_SEED, 12,000
# frames at 30 Hz) that `confgate eval` splits into calibration and test.
# Same seeds and compiler, same bytes.
set(CONFGATE_DATA_DIR ${PROJECT_BINARY_DIR}/share/confgate)
set(CONFGATE_DEFAULT_SEED 2026)
set(CONFGATE_TRAINING_SEED 1)
set(CONFGATE_DEFAULT_DATASET_FILES
  ${CONFGATE_DATA_DIR}/datasets/default.csv ${CONFGATE_DATA_DIR}/models/default_ann.yml
  ${CONFGATE_DATA_DIR}/datasets/default_features.csv ${CONFGATE_DATA_DIR}/datasets/default_training.csv)
# Another build's share/confgate to copy the dataset from instead of making
# it again (the sanitizer build takes the plain build's: same seeds, same
# inputs, and the training step is the build's longest).
set(CONFGATE_DEFAULT_DATASET_FROM "" CACHE PATH "share/confgate of a build of the same sources whose default dataset to copy")
if(CONFGATE_DEFAULT_DATASET_FROM)
  set(copies)
  foreach(file datasets/default.csv models/default_ann.yml datasets/default_features.csv datasets/default_training.csv)
    list(APPEND copies COMMAND ${CMAKE_COMMAND} -E copy ${CONFGATE_DEFAULT_DATASET_FROM}/${file} ${CONFGATE_DATA_DIR}/${file})
  endforeach()
  add_custom_command(
    OUTPUT ${CONFGATE_DEFAULT_DATASET_FILES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CONFGATE_DATA_DIR}/datasets ${CONFGATE_DATA_DIR}/models
    ${copies}
    DEPENDS ${CONFGATE_DEFAULT_DATASET_FROM}/datasets/default.csv ${CONFGATE_DEFAULT_DATASET_FROM}/models/default_ann.yml
    COMMENT "Copying the embedded default dataset from ${CONFGATE_DEFAULT_DATASET_FROM}"
    VERBATIM)
else()
  add_custom_command(
    OUTPUT ${CONFGATE_DEFAULT_DATASET_FILES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CONFGATE_DATA_DIR}/datasets ${CONFGATE_DATA_DIR}/models
    COMMAND confgate sim --scenario tour --frames 12000 --seed ${CONFGATE_TRAINING_SEED}
            --out ${CONFGATE_DATA_DIR}/datasets/default_training.csv --quiet
    # One RPROP run to convergence on every row (a small epsilon, no held-out
    # rows), as the published figures and the golden files were made.
    COMMAND confgate train ${CONFGATE_DATA_DIR}/datasets/default_training.csv --calibration-fraction 1
            --validation-fraction 0 --iterations 15000 --epsilon 1e-10
            --out ${CONFGATE_DATA_DIR}/models/default_ann.yml --quiet
    COMMAND confgate sim --scenario tour --frames 12000 --seed ${CONFGATE_DEFAULT_SEED}
            --out ${CONFGATE_DATA_DIR}/datasets/default_features.csv --quiet
    COMMAND confgate predict ${CONFGATE_DATA_DIR}/datasets/default_features.csv --predictor ann
            --model ${CONFGATE_DATA_DIR}/models/default_ann.yml --out ${CONFGATE_DATA_DIR}/datasets/default.csv --quiet
    DEPENDS confgate ${CONFGATE_BUILTIN_PLUGINS}
    COMMENT "Generating the embedded default dataset (simulate a training run, train the ANN, simulate, predict)"
    VERBATIM)
endif()
add_custom_target(confgate_default_dataset ALL
  DEPENDS ${CONFGATE_DATA_DIR}/datasets/default.csv ${CONFGATE_DATA_DIR}/models/default_ann.yml)
# The figure script goes where the runtime finds it (share/confgate/scripts).
configure_file(${PROJECT_SOURCE_DIR}/scripts/plot_eval.py ${CONFGATE_DATA_DIR}/scripts/plot_eval.py COPYONLY)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/dds/profiles/confgate_profiles.xml ${CONFGATE_DATA_DIR}/dds/confgate_profiles.xml COPYONLY)
install(DIRECTORY ${CONFGATE_DATA_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/confgate)
