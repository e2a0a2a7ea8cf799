# Installs confgate into a temporary prefix, builds examples/custom_proxy
# against it with find_package(confgate), and replays with the plugin loaded
# by name from examples/custom_proxy/gate.yaml.
# Invoked as: cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P this
file(REMOVE_RECURSE ${WORK_DIR})
set(PREFIX ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(LAST_OUTPUT "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/custom_proxy -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${PREFIX})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)

# Installed CLI finds its built-in plugins with no environment variable.
set(ENV{CONFGATE_PLUGIN_PATH} "")
run(${PREFIX}/bin/confgate plugins list)
if(NOT LAST_OUTPUT MATCHES "confgate/StabilityProxy.*${PREFIX}")
  message(FATAL_ERROR "installed confgate does not list its built-ins from the prefix:\n${LAST_OUTPUT}")
endif()

set(ENV{CONFGATE_PLUGIN_PATH} ${WORK_DIR}/build)
run(${PREFIX}/bin/confgate plugins describe example/CentroidJumpProxy)
if(NOT LAST_OUTPUT MATCHES "max_jump")
  message(FATAL_ERROR "describe does not show max_jump:\n${LAST_OUTPUT}")
endif()
run(${PREFIX}/bin/confgate replay ${SOURCE_DIR}/examples/data/sample_sequence.csv
    --config ${SOURCE_DIR}/examples/custom_proxy/gate.yaml --out ${WORK_DIR}/decisions.csv)
file(STRINGS ${WORK_DIR}/decisions.csv lines)
list(GET lines 0 header)
if(NOT header MATCHES ",proxy.jump$")
  message(FATAL_ERROR "no proxy.jump column: ${header}")
endif()
list(FILTER lines INCLUDE REGEX ",HOLD,.*jump")
list(LENGTH lines held_by_jump)
if(held_by_jump EQUAL 0)
  message(FATAL_ERROR "the centroid-jump proxy never failed a frame")
endif()
message(STATUS "custom proxy held ${held_by_jump} frames")
file(REMOVE_RECURSE ${WORK_DIR})
