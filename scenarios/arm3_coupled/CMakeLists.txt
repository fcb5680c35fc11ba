# Paper 001: the 3-DOF arm under input and structural coupled uncertainties, NNAC with
# coupling-uncertainty compensation against NNAC without it and conventional AC.
fbsim_add_scenario(arm3_coupled LIBRARY fbsim_arm3_scenario SOURCES arm3_coupled_run.cpp)

# Smoke tests: a short run of all three controllers writes every output; --help and
# --print-config work; bad input is refused with a message naming the problem, and a run
# that diverges exits non-zero without leaving outputs behind.
set(smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke)
add_test(NAME arm3_coupled_smoke COMMAND arm3_coupled --t-end 1.5 --quiet --out ${smoke}/run)
set_tests_properties(arm3_coupled_smoke PROPERTIES PASS_REGULAR_EXPRESSION "claim \\(nnac_cuc")
add_test(NAME arm3_coupled_smoke_outputs COMMAND ${CMAKE_COMMAND} -E cat
  ${smoke}/run/comparison.json ${smoke}/run/nnac_cuc/summary.json ${smoke}/run/nnac/data.csv ${smoke}/run/ac/summary.json)
set_tests_properties(arm3_coupled_smoke_outputs PROPERTIES DEPENDS arm3_coupled_smoke
  PASS_REGULAR_EXPRESSION "claim_holds.*rms_norm_after_t_start_rad.*t,yd_1")
add_test(NAME arm3_coupled_single_controller COMMAND arm3_coupled --t-end 1.2 --quiet --controller ac --out ${smoke}/single)
set_tests_properties(arm3_coupled_single_controller PROPERTIES PASS_REGULAR_EXPRESSION "claim not evaluated")
add_test(NAME arm3_coupled_help COMMAND arm3_coupled --help)
set_tests_properties(arm3_coupled_help PROPERTIES PASS_REGULAR_EXPRESSION "--config.*--controller")
add_test(NAME arm3_coupled_print_config COMMAND arm3_coupled --print-config)
set_tests_properties(arm3_coupled_print_config PROPERTIES PASS_REGULAR_EXPRESSION "\"eps_v\"")
fbsim_add_failure_test(arm3_coupled_rejects_bad_dt "simulation.dt"
  $<TARGET_FILE:arm3_coupled> --set simulation.dt=-1 --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_t_end_before_t_start "evaluation.t_start"
  $<TARGET_FILE:arm3_coupled> --t-end 0.5 --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_unknown_key "unknown key 'controller.no_such_gain'"
  $<TARGET_FILE:arm3_coupled> --set controller.no_such_gain=1 --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_bad_config_file "eps_v"
  $<TARGET_FILE:arm3_coupled> --config ${CMAKE_CURRENT_SOURCE_DIR}/bad_config.json --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_bad_controller "expected nnac_cuc, nnac or ac"
  $<TARGET_FILE:arm3_coupled> --controller pid --out ${smoke}/bad)
# A tiny divergence bound makes the first step "diverge": non-zero exit, clear message.
fbsim_add_failure_test(arm3_coupled_reports_divergence "diverged at t = 0"
  $<TARGET_FILE:arm3_coupled> --set evaluation.max_error_norm=0.01 --t-end 1.2 --quiet --out ${smoke}/diverged)
# A real instability (Gamma_r = 1 makes phi_rho's gain 16 rho / (Gamma_r eps_rho^2) too stiff
# for dt = 1 ms): stopped by the torque bound with a message naming the controller.
fbsim_add_failure_test(arm3_coupled_reports_unstable_gains "nnac_cuc diverged at t = 0.0.*max_abs_torque"
  $<TARGET_FILE:arm3_coupled> --set controller.Gamma_r=1 --t-end 1.2 --quiet --out ${smoke}/unstable)
# ... and leaves nothing behind (neither the folder nor its staging copy).
add_test(NAME arm3_coupled_divergence_leaves_nothing COMMAND ${CMAKE_COMMAND}
  -DFBSIM_PATHS=${smoke}/diverged;${smoke}/.diverged.fbsim-staging-* -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_absent.cmake)
set_tests_properties(arm3_coupled_divergence_leaves_nothing PROPERTIES DEPENDS arm3_coupled_reports_divergence)

# Frames: a few rendered PNGs of the requested size that are not blank.
add_test(NAME arm3_coupled_frames COMMAND arm3_coupled --controller nnac_cuc --t-end 0.3 --set evaluation.t_start=0.1 --fps 20 --size 320x240
         --frames ${smoke}/frames --out ${smoke}/frames_run --quiet)
set_tests_properties(arm3_coupled_frames PROPERTIES FIXTURES_SETUP arm3_coupled_frames)
add_test(NAME arm3_coupled_frames_check COMMAND /usr/bin/python3 ${FBSIM_SCRIPTS_DIR}/check_frames.py
         ${smoke}/frames 320x240 5)
set_tests_properties(arm3_coupled_frames_check PROPERTIES FIXTURES_REQUIRED arm3_coupled_frames)

# Numeric inputs and memory (docs/reliability.md, "Numeric inputs and robot checks, per
# scenario"): refused before the run, naming the key; the memory estimate and its limit.
# (--t-end 0 / -1 / -0 / nan reach the config only once main.cpp passes every given value.)
fbsim_add_failure_test(arm3_coupled_rejects_zero_t_end "arm3_coupled: error: config: 'simulation.t_end' must be in \\(0, 1e5\\] s \\(got 0\\)"
  $<TARGET_FILE:arm3_coupled> --set simulation.t_end=0 --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_long_horizon
  "arm3_coupled: error: config: 'simulation.t_end' = 100000 s with 'simulation.dt' = 0.001 s: the run would keep about 28.3 GiB in memory .*limit of 2 GiB"
  $<TARGET_FILE:arm3_coupled> --t-end 1e5 --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_tiny_dt
  "arm3_coupled: error: config: 'simulation.t_end' = 20 s with 'simulation.dt' = 1e-09 s: the run would keep about"
  $<TARGET_FILE:arm3_coupled> --set simulation.dt=1e-9 --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_horizontal_gravity "arm3_coupled: error: config: 'simulation.gravity' must be vertical"
  $<TARGET_FILE:arm3_coupled> --set simulation.gravity=[9.81,0,0] --out ${smoke}/bad)
fbsim_add_failure_test(arm3_coupled_rejects_repeated_controller "'evaluation.controllers': 'ac' appears twice"
  $<TARGET_FILE:arm3_coupled> --set "evaluation.controllers=[\"ac\",\"ac\"]" --out ${smoke}/bad)
# The issue's URDF: joint 1 prismatic (simulated another robot without a word before).
file(READ ${FBSIM_ASSETS_DIR}/arm3/arm3.urdf _arm3_urdf)
string(REPLACE "<joint name=\"joint1\" type=\"continuous\">"
  "<joint name=\"joint1\" type=\"prismatic\"><limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/>" _arm3_urdf "${_arm3_urdf}")
file(WRITE ${smoke}/arm3_prismatic_joint1.urdf "${_arm3_urdf}")
fbsim_add_failure_test(arm3_coupled_rejects_prismatic_joint
  "arm3_coupled: error: .*arm3_prismatic_joint1\\.urdf: joint 'joint1' is prismatic, not revolute \\(arm3_coupled simulates the planar arm of \\(51\\): three revolute joints"
  $<TARGET_FILE:arm3_coupled> --t-end 1.5 --quiet --set simulation.urdf=${smoke}/arm3_prismatic_joint1.urdf --out ${smoke}/bad)
# Determinism: two runs of one config write the same bytes in every file.
fbsim_add_determinism_test(arm3_coupled WORK ${smoke} MIN_FILES 8 ARGS --t-end 1.2 --quiet)

# --t-end from the command line is checked like the config value (not silently ignored).
foreach(_v nan 0 -0 -1)
  fbsim_add_failure_test(arm3_coupled_rejects_cli_t_end_${_v} "arm3_coupled: error: config: 'simulation.t_end' must be in \\(0, 1e5\\] s \\(got ${_v}\\)"
    $<TARGET_FILE:arm3_coupled> --t-end ${_v} --out ${smoke}/bad)
endforeach()
