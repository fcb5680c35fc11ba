# arm2_delay: paper 000 (Ren, Sun & Fu 2014), two-link arm with input delay, energy-based
# adaptive L2 controller, against the Bullet arm (assets/arm2/arm2.urdf).
# The top-level CMakeLists.txt calls enable_testing() after add_subdirectory(scenarios): the
# add_test() calls below would be dropped, and ctest never reads this folder because
# scenarios/ gets no CTestTestfile. Until that order changes, enable testing here and have
# the top-level test file include this folder's (CMAKE_TESTING_ENABLED is set once
# enable_testing() has run in a parent, and then nothing extra is done).
if(NOT CMAKE_TESTING_ENABLED)
  enable_testing()
  set_property(DIRECTORY ${CMAKE_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES
    ${CMAKE_CURRENT_BINARY_DIR}/CTestTestfile.cmake)
endif()

add_executable(arm2_delay main.cpp)
target_link_libraries(arm2_delay PRIVATE fbsim_scenario CLI11::CLI11)
fbsim_target_warnings(arm2_delay)

# Smoke tests (short horizons). Outputs go to the build tree, one folder per test (ctest -j).
set(ARM2_SMOKE_OUT ${CMAKE_CURRENT_BINARY_DIR}/smoke_out)
add_test(NAME arm2_delay_help COMMAND arm2_delay --help)
set_tests_properties(arm2_delay_help PROPERTIES PASS_REGULAR_EXPRESSION "--print-config")
add_test(NAME arm2_delay_print_config COMMAND arm2_delay --print-config)
set_tests_properties(arm2_delay_print_config PROPERTIES PASS_REGULAR_EXPRESSION "\"payload_mass\": 0.5")
add_test(NAME arm2_delay_smoke COMMAND arm2_delay --t-end 0.5 --out ${ARM2_SMOKE_OUT}/all)
set_tests_properties(arm2_delay_smoke PROPERTIES PASS_REGULAR_EXPRESSION "h2.5_X02: .*steps/s")
add_test(NAME arm2_delay_one_case COMMAND arm2_delay --t-end 0.2 --case h0.5_X01 --set controller.law=pre_feedback
  --out ${ARM2_SMOKE_OUT}/one)
set_tests_properties(arm2_delay_one_case PROPERTIES PASS_REGULAR_EXPRESSION "h0.5_X01: .*steps/s")
# Bad input: each must exit non-zero with a message naming the problem.
add_test(NAME arm2_delay_bad_gamma COMMAND arm2_delay --t-end 0.1 --set controller.gamma=2.0 --out ${ARM2_SMOKE_OUT}/bad_gamma)
set_tests_properties(arm2_delay_bad_gamma PROPERTIES WILL_FAIL TRUE)
add_test(NAME arm2_delay_bad_gamma_message COMMAND arm2_delay --t-end 0.1 --set controller.gamma=2.0 --out ${ARM2_SMOKE_OUT}/bad_gamma_message)
set_tests_properties(arm2_delay_bad_gamma_message PROPERTIES PASS_REGULAR_EXPRESSION "gamma\\^2 > max\\(k_d1, k_d2\\)")
add_test(NAME arm2_delay_bad_key COMMAND arm2_delay --set controller.no_such_gain=1 --out ${ARM2_SMOKE_OUT}/bad_key)
set_tests_properties(arm2_delay_bad_key PROPERTIES WILL_FAIL TRUE)
add_test(NAME arm2_delay_bad_payload COMMAND arm2_delay --set plant.payload_mass=0 --out ${ARM2_SMOKE_OUT}/bad_payload)
set_tests_properties(arm2_delay_bad_payload PROPERTIES WILL_FAIL TRUE)
add_test(NAME arm2_delay_bad_case COMMAND arm2_delay --case no_such_case --out ${ARM2_SMOKE_OUT}/bad_case)
set_tests_properties(arm2_delay_bad_case PROPERTIES WILL_FAIL TRUE)
add_test(NAME arm2_delay_arm_urdf_mismatch COMMAND arm2_delay --set arm.lc1=0.4 --out ${ARM2_SMOKE_OUT}/bad_urdf)
set_tests_properties(arm2_delay_arm_urdf_mismatch PROPERTIES WILL_FAIL TRUE)
# A diverging configuration (delayed damping far above the undelayed one) stops with an error.
add_test(NAME arm2_delay_diverges COMMAND arm2_delay --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/diverging.json
  --out ${ARM2_SMOKE_OUT}/diverging)
set_tests_properties(arm2_delay_diverges PROPERTIES WILL_FAIL TRUE)
add_test(NAME arm2_delay_diverges_message COMMAND arm2_delay --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/diverging.json
  --out ${ARM2_SMOKE_OUT}/diverging_message)
set_tests_properties(arm2_delay_diverges_message PROPERTIES PASS_REGULAR_EXPRESSION "diverged at t = ")

# Frames: a few rendered PNGs of the requested size that are not blank.
add_test(NAME arm2_delay_frames COMMAND arm2_delay --case h0.5_X02 --t-end 0.3 --fps 20 --size 320x240
         --frames ${ARM2_SMOKE_OUT}/frames --out ${ARM2_SMOKE_OUT}/frames_run)
set_tests_properties(arm2_delay_frames PROPERTIES FIXTURES_SETUP arm2_delay_frames)
add_test(NAME arm2_delay_frames_check COMMAND /usr/bin/python3 ${FBSIM_SCRIPTS_DIR}/check_frames.py
         ${ARM2_SMOKE_OUT}/frames 320x240 5)
set_tests_properties(arm2_delay_frames_check PROPERTIES FIXTURES_REQUIRED arm2_delay_frames)

# Numeric inputs and memory (docs/reliability.md, "Numeric inputs and robot checks, per
# scenario"): refused before the run, naming the key; the memory estimate and its limit.
fbsim_add_failure_test(arm2_delay_rejects_nan_t_end "arm2_delay: error: config: 't_end' must be in \\[dt, 1e5\\] s \\(got nan\\)"
  $<TARGET_FILE:arm2_delay> --t-end nan --out ${ARM2_SMOKE_OUT}/bad_numbers)
fbsim_add_failure_test(arm2_delay_rejects_zero_t_end "arm2_delay: error: config: 't_end' must be in \\[dt, 1e5\\] s \\(got 0\\)"
  $<TARGET_FILE:arm2_delay> --t-end 0 --out ${ARM2_SMOKE_OUT}/bad_numbers)
fbsim_add_failure_test(arm2_delay_rejects_negative_zero_t_end "arm2_delay: error: config: 't_end' must be in .*\\(got -0\\)"
  $<TARGET_FILE:arm2_delay> --t-end -0 --out ${ARM2_SMOKE_OUT}/bad_numbers)
fbsim_add_failure_test(arm2_delay_rejects_long_horizon
  "arm2_delay: error: config: 't_end' = 100000 s with 'dt' = 0.001 s: the run would keep about 6.71 GiB in memory .*limit of 2 GiB"
  $<TARGET_FILE:arm2_delay> --t-end 1e5 --out ${ARM2_SMOKE_OUT}/bad_numbers)
fbsim_add_failure_test(arm2_delay_rejects_tiny_dt
  "arm2_delay: error: config: 'cases\\[2\\].delay' = 2.5 s with 'dt' = 1e-09 s: the run would keep about 74.5 GiB"
  $<TARGET_FILE:arm2_delay> --set dt=1e-9 --out ${ARM2_SMOKE_OUT}/bad_numbers)
file(WRITE ${ARM2_SMOKE_OUT}/huge_delay.json "{\"cases\": [{\"name\": \"huge\", \"delay\": 1e308, \"x0\": [1.57, 0, 0, 0]}]}\n")
fbsim_add_failure_test(arm2_delay_rejects_huge_delay
  "arm2_delay: error: config: 'cases\\[0\\].delay' = 1e\\+308 s with 'dt' = 0.001 s: the run would keep about inf bytes"
  $<TARGET_FILE:arm2_delay> --config ${ARM2_SMOKE_OUT}/huge_delay.json --out ${ARM2_SMOKE_OUT}/bad_numbers)
fbsim_add_failure_test(arm2_delay_rejects_negative_gain "arm2_delay: error: config: 'controller.k_d\\[1\\]' must be positive"
  $<TARGET_FILE:arm2_delay> --set controller.k_d=[10,-5] --out ${ARM2_SMOKE_OUT}/bad_numbers)
# A URDF that is not the 2-revolute-joint arm (joint2 prismatic): refused naming file and joint.
file(READ ${FBSIM_ASSETS_DIR}/arm2/arm2.urdf _arm2_urdf)
string(REPLACE "<joint name=\"joint2\" type=\"revolute\">" "<joint name=\"joint2\" type=\"prismatic\">" _arm2_urdf "${_arm2_urdf}")
file(WRITE ${ARM2_SMOKE_OUT}/arm2_prismatic_joint2.urdf "${_arm2_urdf}")
fbsim_add_failure_test(arm2_delay_rejects_prismatic_joint
  "arm2_delay: error: .*arm2_prismatic_joint2\\.urdf: arm2 scenario: joint 'joint2' must be revolute about -y"
  $<TARGET_FILE:arm2_delay> --t-end 0.01 --set plant.urdf=${ARM2_SMOKE_OUT}/arm2_prismatic_joint2.urdf
  --out ${ARM2_SMOKE_OUT}/bad_numbers)
# Determinism: two runs of one config write the same bytes in every file.
fbsim_add_determinism_test(arm2_delay WORK ${ARM2_SMOKE_OUT} MIN_FILES 8 ARGS --t-end 1.2)
# --video with the ffmpeg of scripts/packages.txt: the MP4 decodes to the frames written.
add_test(NAME arm2_delay_video COMMAND arm2_delay --case h0.5_X02 --t-end 0.3 --fps 20 --size 320x240
         --frames ${ARM2_SMOKE_OUT}/video_frames --video ${ARM2_SMOKE_OUT}/video/arm2.mp4 --out ${ARM2_SMOKE_OUT}/video_run)
set_tests_properties(arm2_delay_video PROPERTIES FIXTURES_SETUP arm2_delay_video)
add_test(NAME arm2_delay_video_check COMMAND ${CMAKE_COMMAND} -DFBSIM_VIDEO=${ARM2_SMOKE_OUT}/video/arm2_h0.5_X02.mp4
         -DFBSIM_FRAMES=${ARM2_SMOKE_OUT}/video_frames/h0.5_X02 -DFBSIM_WIDTH=320 -DFBSIM_HEIGHT=240
         -P ${CMAKE_SOURCE_DIR}/tests/check_video.cmake)
set_tests_properties(arm2_delay_video_check PROPERTIES FIXTURES_REQUIRED arm2_delay_video)
