# Passes when `--print-config` output fed back as `--config` reproduces the run byte for
# byte (docs/architecture.md, "Config"): runs FBSIM_BIN with FBSIM_ARGS (a ;-list, config
# options such as --t-end, --set, --run) into FBSIM_WORK/a, prints the config of the same
# arguments to FBSIM_WORK/config.json, runs FBSIM_BIN --config FBSIM_WORK/config.json
# (with FBSIM_QUIET, options that are not config) into FBSIM_WORK/b, and compares the two
# output trees except timing.json (tests/compare_output_trees.cmake).
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${FBSIM_WORK}")
file(MAKE_DIRECTORY "${FBSIM_WORK}")
execute_process(COMMAND "${FBSIM_BIN}" ${FBSIM_ARGS} --print-config
  OUTPUT_FILE "${FBSIM_WORK}/config.json" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "--print-config failed (${rc})")
endif()
execute_process(COMMAND "${FBSIM_BIN}" ${FBSIM_ARGS} ${FBSIM_QUIET} --out "${FBSIM_WORK}/a" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run with the arguments failed (${rc})")
endif()
execute_process(COMMAND "${FBSIM_BIN}" --config "${FBSIM_WORK}/config.json" ${FBSIM_QUIET} --out "${FBSIM_WORK}/b"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run with --config of the printed config failed (${rc})")
endif()
set(FBSIM_A "${FBSIM_WORK}/a")
set(FBSIM_B "${FBSIM_WORK}/b")
set(FBSIM_IGNORE timing.json)
include("${CMAKE_CURRENT_LIST_DIR}/compare_output_trees.cmake")
