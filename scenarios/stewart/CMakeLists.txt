# Paper 002: the Stewart platform under TCAC and the AC baseline (scripts/run.sh's main job).
fbsim_add_scenario(stewart LIBRARY fbsim_stewart_scenario SOURCES stewart_config.cpp stewart_recovery.cpp stewart_run.cpp)

set(smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke)
add_test(NAME stewart_smoke COMMAND stewart --t-end 0.05 --out ${smoke}/run)
add_test(NAME stewart_help COMMAND stewart --help)
set_tests_properties(stewart_help PROPERTIES PASS_REGULAR_EXPRESSION "--config")
fbsim_add_failure_test(stewart_rejects_bad_dt "dt" $<TARGET_FILE:stewart> --set dt=-1 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_unknown_key "unknown key 'no_such_key'" $<TARGET_FILE:stewart> --set no_such_key=1 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_bad_preset "nonexistent" $<TARGET_FILE:stewart> --set geometry=nonexistent --out ${smoke}/bad_preset)
fbsim_add_failure_test(stewart_rejects_unknown_gain_set "'nope' is not defined" $<TARGET_FILE:stewart> --gain-set nope --out ${smoke}/bad)
fbsim_add_failure_test(stewart_stroke_limits_refuse_q0 "needs leg 2 of length 4.98.* outside its range" $<TARGET_FILE:stewart>
                       --set leg_stroke_limits=true --set solver=sequential_impulse --out ${smoke}/bad_stroke)
fbsim_add_failure_test(stewart_stroke_limits_need_a_bullet_solver
                       "'leg_stroke_limits' = true needs 'solver' sequential_impulse or mlcp_dantzig"
                       $<TARGET_FILE:stewart> --set leg_stroke_limits=true --out ${smoke}/bad_stroke)
fbsim_add_failure_test(stewart_rejects_unknown_fault "unknown fault 'gravity'" $<TARGET_FILE:stewart> --set fault=gravity --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_bad_model_check "model_check.frequency" $<TARGET_FILE:stewart>
                       --set model_check.frequency=0 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_bad_loop_projection "unknown loop projection 'legs'" $<TARGET_FILE:stewart>
                       --set loop_projection=legs --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_bad_gain_override "gain_set_overrides.scaled.tcac" $<TARGET_FILE:stewart>
                       --set gain_set_overrides.scaled.tcac.alpah=0.7 --out ${smoke}/bad)

# Frames: a few rendered PNGs of the requested size that are not blank.
add_test(NAME stewart_frames COMMAND stewart --gain-set scaled --run tcac --t-end 0.2 --fps 20 --size 320x240
         --frames ${smoke}/frames --out ${smoke}/frames_run --quiet)
set_tests_properties(stewart_frames PROPERTIES FIXTURES_SETUP stewart_frames)
add_test(NAME stewart_frames_check COMMAND /usr/bin/python3 ${FBSIM_SCRIPTS_DIR}/check_frames.py ${smoke}/frames 320x240 4)
set_tests_properties(stewart_frames_check PROPERTIES FIXTURES_REQUIRED stewart_frames)

# Numeric inputs and memory (docs/reliability.md, "Numeric inputs and robot checks, per
# scenario"): refused before the run, naming the key; the memory estimate and its limit.
# (--t-end 0 / -1 / -0 / nan reach the config only once main.cpp passes every given value.)
fbsim_add_failure_test(stewart_rejects_zero_t_end "stewart: error: config: 't_end' must be in \\(0, 1e4\\] s \\(got 0\\)"
  $<TARGET_FILE:stewart> --set t_end=0 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_partial_step "stewart: error: config: 't_end' must be a whole number of steps dt"
  $<TARGET_FILE:stewart> --t-end 0.0505 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_long_horizon
  "stewart: error: config: 't_end' = 10000 s with 'dt' = 0.001 s: the run would keep about 4.69 GiB in memory .*limit of 2 GiB"
  $<TARGET_FILE:stewart> --t-end 1e4 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_tiny_dt "stewart: error: config: 't_end' = 5 s with 'dt' = 1e-09 s: the run would keep about"
  $<TARGET_FILE:stewart> --set dt=1e-9 --out ${smoke}/bad)
fbsim_add_failure_test(stewart_rejects_impulse_before_its_start "stewart: error: config: 'impulse.t_off' must be later than impulse.t_on"
  $<TARGET_FILE:stewart> --set impulse.t_off=0.3 --out ${smoke}/bad)
# Determinism: two runs of one config write the same bytes in every file but timing.json.
fbsim_add_determinism_test(stewart WORK ${smoke} MIN_FILES 12 ARGS --gain-set scaled --t-end 0.45 --set model_check.t_end=0.6 --quiet)

# --t-end from the command line is checked like the config value (not silently ignored).
foreach(_v nan 0 -0 -1)
  fbsim_add_failure_test(stewart_rejects_cli_t_end_${_v} "stewart: error: config: 't_end' must be in \\(0, 1e4\\] s"
    $<TARGET_FILE:stewart> --t-end ${_v} --out ${smoke}/bad)
endforeach()
