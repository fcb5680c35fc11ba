# stewart_jacobian: prints leg lengths, J_L = dL/dq and cond(J_L) for a Stewart preset and pose as JSON.
add_executable(stewart_jacobian main.cpp)
target_link_libraries(stewart_jacobian PRIVATE fbsim_parsers CLI11::CLI11)
target_compile_definitions(stewart_jacobian PRIVATE FBSIM_ASSETS_DIR="${FBSIM_ASSETS_DIR}")
fbsim_target_warnings(stewart_jacobian)

# Smoke tests: the default run prints the three keys; the paper's q(0) -> qd line reports a
# det(J_L) sign change (yaw passes pi/2); bad input exits non-zero with a message.
add_test(NAME stewart_jacobian_smoke COMMAND stewart_jacobian)
set_tests_properties(stewart_jacobian_smoke PROPERTIES
  PASS_REGULAR_EXPRESSION "\"condition_number\".*\"jacobian\".*\"leg_lengths\"")
add_test(NAME stewart_jacobian_line_smoke
  COMMAND stewart_jacobian --preset lebret36 --pose 0.6 0.4 1.2 0.4 1 2 --line-to 0.3 0.2 0.6 0.2 0.5 1 --samples 50)
set_tests_properties(stewart_jacobian_line_smoke PROPERTIES
  PASS_REGULAR_EXPRESSION "\"determinant_sign_changes\": \\[[ \n]*\\{")
# Refused, and for the right reason (fbsim_add_failure_test: non-zero exit AND message).
fbsim_add_failure_test(stewart_jacobian_bad_pose_size "--pose: At least 6 required" $<TARGET_FILE:stewart_jacobian> --pose 0 0 0 0 0)
fbsim_add_failure_test(stewart_jacobian_bad_pose_value "--pose value 3 is not finite" $<TARGET_FILE:stewart_jacobian> --pose 0 0 nan 0 0 0)
fbsim_add_failure_test(stewart_jacobian_bad_preset "stewart preset 'no_such_preset'" $<TARGET_FILE:stewart_jacobian> --preset no_such_preset)
fbsim_add_failure_test(stewart_jacobian_bad_geometry "field 'neutral_height'" $<TARGET_FILE:stewart_jacobian> --geometry ${CMAKE_CURRENT_SOURCE_DIR}/bad_geometry.json)

# Non-finite results are refused, not printed as null.
fbsim_add_failure_test(stewart_jacobian_rejects_huge_pose "stewart_jacobian: error: result 'condition_number' is not finite \\(inf\\): the pose is beyond the range" $<TARGET_FILE:stewart_jacobian> --pose 1e308 0 0 0 0 0)
fbsim_add_failure_test(stewart_jacobian_rejects_singular_pose "stewart_jacobian: error: result 'condition_number' is not finite \\(inf\\): J_L is singular" $<TARGET_FILE:stewart_jacobian> --pose 2 0 -2 0 0 0)
