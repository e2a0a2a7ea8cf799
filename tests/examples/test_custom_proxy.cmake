# Installs confgate into a temporary prefix, builds examples/custom_proxy
# (a proxy and a v2 policy in one library) against it with
# find_package(confgate), replays with the proxy loaded by name from
# examples/custom_proxy/gate.yaml, and evaluates both through
# examples/custom_proxy/experiment.yaml.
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

# The example's policy and proxy under `confgate eval`: in every output.
run(${PREFIX}/bin/confgate plugins describe example/SlewLimitHold)
if(NOT LAST_OUTPUT MATCHES "max_rate_deg_s")
  message(FATAL_ERROR "describe does not show max_rate_deg_s:\n${LAST_OUTPUT}")
endif()
run(${PREFIX}/bin/confgate eval --config ${SOURCE_DIR}/examples/custom_proxy/experiment.yaml
    --out ${WORK_DIR}/eval --no-figures)
message(STATUS "${LAST_OUTPUT}")
file(READ ${WORK_DIR}/eval/tables.md tables)
file(READ ${WORK_DIR}/eval/report.md report)
file(READ ${WORK_DIR}/eval/results.csv results)
file(READ ${WORK_DIR}/eval/calibration.csv calibration)
foreach(needle "Clean sequence, slew HOLD policy" "`full_jump`" "MAE Issued slew")
  if(NOT tables MATCHES "${needle}")
    message(FATAL_ERROR "tables.md lacks '${needle}':\n${tables}")
  endif()
endforeach()
foreach(needle "slew = example/SlewLimitHold" "jump = example/CentroidJumpProxy" "jump.max_jump = [0-9.e-]+ \\(calibrated on `full_jump`\\)"
        "stability.tau_sigma = [0-9.e-]+ \\(calibrated on Full gate\\)"
        "full_jump` = area \\+ stability \\+ jump, debounce 3 frames" "centroid_slew.png")
  if(NOT report MATCHES "${needle}")
    message(FATAL_ERROR "report.md lacks '${needle}':\n${report}")
  endif()
endforeach()
if(NOT results MATCHES "\nclean,0,full_jump,slew,")
  message(FATAL_ERROR "results.csv has no clean full_jump x slew row")
endif()
# The paper's sweep (on full) is calibration.csv; max_jump's, on full_jump, is a stage of its own.
if(NOT calibration MATCHES "^tau_area,tau_sigma,exec_frac")
  message(FATAL_ERROR "calibration.csv is not the paper's sweep:\n${calibration}")
endif()
# calibration.mode joint: one sweep of all three on the gate with the most free thresholds, which
# moves the paper's tau_sigma away from the value its own full gate calibrates.
file(READ ${SOURCE_DIR}/examples/custom_proxy/experiment.yaml experiment)
file(WRITE ${WORK_DIR}/joint.yaml "${experiment}  calibration: {mode: joint, points: 8}\n")
run(${PREFIX}/bin/confgate eval --config ${WORK_DIR}/joint.yaml --out ${WORK_DIR}/joint --no-figures)
file(READ ${WORK_DIR}/joint/report.md joint_report)
# (A sanitizer build trains the embedded ANN to other last bits: the values are compared, not spelled.)
string(REGEX MATCH "stability.tau_sigma = ([0-9.e-]+) \\(calibrated on Full gate\\)" staged "${report}")
set(staged_sigma "${CMAKE_MATCH_1}")
string(REGEX MATCH "stability.tau_sigma = ([0-9.e-]+) \\(calibrated on `full_jump`\\)" joint "${joint_report}")
set(joint_sigma "${CMAKE_MATCH_1}")
if(NOT joint_report MATCHES "jump.max_jump = [0-9.e-]+ \\(calibrated on `full_jump`\\)" OR "${joint_sigma}" STREQUAL ""
   OR "${staged_sigma}" STREQUAL "" OR joint_sigma STREQUAL staged_sigma)
  message(FATAL_ERROR "joint calibration did not sweep the three on full_jump (tau_sigma ${joint_sigma} vs the "
                      "staged ${staged_sigma}):\n${joint_report}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
