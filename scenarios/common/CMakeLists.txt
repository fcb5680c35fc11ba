# Command-line tests of the shared runner: --out refusals, the lock, SIGINT / SIGTERM /
# SIGKILL, --plots failing and the exit codes, against all four binaries
# (tests/cli_outputs.sh, one ctest test per case; docs/reliability.md, "Outputs").
# The library itself is defined in scenarios/CMakeLists.txt; this file is picked up there
# because it globs every subfolder that has a CMakeLists.txt.
set(FBSIM_CLI_OUTPUTS_WORK ${CMAKE_CURRENT_BINARY_DIR}/cli_outputs)
foreach(_case file_refused user_folder_refused special_paths_refused partial_untouched symlink_refused
              rerun_replaces concurrent_refused sigint_cleans_up sigterm_cleans_up sigkill_stale_removed
              plots_fail_keeps_results exit_codes)
  add_test(NAME output_cli_${_case}
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli_outputs.sh ${_case} ${FBSIM_CLI_OUTPUTS_WORK}
                   $<TARGET_FILE:stewart> $<TARGET_FILE:arm2_delay> $<TARGET_FILE:arm3_coupled>
                   $<TARGET_FILE:stewart_jacobian>)
  set_tests_properties(output_cli_${_case} PROPERTIES TIMEOUT 300)
endforeach()
