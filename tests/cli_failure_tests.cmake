# Malformed URDF given to a scenario binary: a clear error naming the file and the
# problem and a non-zero exit, never a crash. Included from tests/CMakeLists.txt.
#
# Each model below is a small valid arm (fixed root "base", moving link "arm" on joint
# "shoulder", a distractor link "camera" on a fixed joint) with ONE defect. They are
# written into the build tree at configure time and handed to the binaries through the
# config key that names the URDF (arm2_delay: plant.urdf, arm3_coupled: simulation.urdf;
# both take an absolute path). The regex requires "<binary>: error: " (what guardedMain
# prints for an exception), so a crash, which exits non-zero without it, fails the test.
# tests/test_urdf_model.cpp checks the same defects, and more, in-process.

set(FBSIM_BAD_URDF_DIR ${CMAKE_CURRENT_BINARY_DIR}/bad_urdf)
set(FBSIM_BAD_URDF_OUT ${CMAKE_CURRENT_BINARY_DIR}/bad_urdf_out)

set(_good_arm_link [=[
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>]=])
set(_good_shoulder [=[
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>]=])

# Writes ${FBSIM_BAD_URDF_DIR}/<name>.urdf from the arm with `arm_link` and `shoulder`.
function(_fbsim_write_bad_urdf name arm_link shoulder)
  file(WRITE ${FBSIM_BAD_URDF_DIR}/${name}.urdf "<?xml version=\"1.0\"?>
<robot name=\"arm_test\">
  <link name=\"base\"/>
  <link name=\"camera\">
    <inertial><mass value=\"0.2\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial>
  </link>
  <joint name=\"camera_mount\" type=\"fixed\"><parent link=\"base\"/><child link=\"camera\"/>
    <origin xyz=\"0.1 0 0.2\"/></joint>
${arm_link}
${shoulder}
</robot>
")
endfunction()

_fbsim_write_bad_urdf(syntax_error [=[
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5">
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>]=] "${_good_shoulder}")
_fbsim_write_bad_urdf(missing_inertial [=[<link name="arm"/>]=] "${_good_shoulder}")
_fbsim_write_bad_urdf(zero_mass [=[
  <link name="arm">
    <inertial><mass value="0"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>]=] "${_good_shoulder}")
_fbsim_write_bad_urdf(negative_mass [=[
  <link name="arm">
    <inertial><mass value="-1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>]=] "${_good_shoulder}")
# Positive diagonal, eigenvalue 0.01 - 0.02 < 0.
_fbsim_write_bad_urdf(indefinite_inertia [=[
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>]=] "${_good_shoulder}")
_fbsim_write_bad_urdf(unknown_joint_type "${_good_arm_link}" [=[
  <joint name="shoulder" type="spherical"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>]=])
_fbsim_write_bad_urdf(missing_parent "${_good_arm_link}" [=[
  <joint name="shoulder" type="revolute"><parent link="torso"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>]=])
_fbsim_write_bad_urdf(missing_child "${_good_arm_link}" [=[
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="forearm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>]=])
_fbsim_write_bad_urdf(missing_mesh [=[
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="meshes/forearm.stl"/></geometry></visual>
  </link>]=] "${_good_shoulder}")

# name -> regex the binary's output must match (file name, then the problem).
set(_bad_urdf_cases
  syntax_error       "syntax_error\\.urdf: invalid URDF"
  missing_inertial   "missing_inertial\\.urdf: link 'arm' has no <inertial>"
  zero_mass          "zero_mass\\.urdf: link 'arm': mass must be positive and finite"
  negative_mass      "negative_mass\\.urdf: link 'arm': mass must be positive and finite"
  indefinite_inertia "indefinite_inertia\\.urdf: link 'arm': inertia tensor is not positive definite"
  unknown_joint_type "unknown_joint_type\\.urdf: invalid URDF: .*shoulder.*spherical"
  missing_parent     "missing_parent\\.urdf: invalid URDF: .*torso.*shoulder"
  missing_child      "missing_child\\.urdf: invalid URDF: .*forearm.*shoulder"
  missing_mesh       "missing_mesh\\.urdf: link 'arm' visual 0: mesh file 'meshes/forearm\\.stl' not found"
)

list(LENGTH _bad_urdf_cases _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE 0 ${_last} 2)
  math(EXPR _j "${_i} + 1")
  list(GET _bad_urdf_cases ${_i} _case)
  list(GET _bad_urdf_cases ${_j} _regex)
  fbsim_add_failure_test(arm2_delay_bad_urdf_${_case} "arm2_delay: error: .*${_regex}"
    $<TARGET_FILE:arm2_delay> --t-end 0.01 --set plant.urdf=${FBSIM_BAD_URDF_DIR}/${_case}.urdf
    --out ${FBSIM_BAD_URDF_OUT}/arm2_${_case})
endforeach()

# A URDF path that does not exist.
fbsim_add_failure_test(arm2_delay_missing_urdf_file "arm2_delay: error: .*no_such_model\\.urdf: cannot open URDF file"
  $<TARGET_FILE:arm2_delay> --t-end 0.01 --set plant.urdf=${FBSIM_BAD_URDF_DIR}/no_such_model.urdf
  --out ${FBSIM_BAD_URDF_OUT}/arm2_missing_file)

# A refused model leaves no outputs behind (neither the folder nor its staging copy).
add_test(NAME arm2_delay_bad_urdf_leaves_nothing COMMAND ${CMAKE_COMMAND}
  "-DFBSIM_PATHS=${FBSIM_BAD_URDF_OUT}/arm2_zero_mass;${FBSIM_BAD_URDF_OUT}/.arm2_zero_mass.fbsim-staging-*"
  -P ${CMAKE_SOURCE_DIR}/scenarios/arm3_coupled/expect_absent.cmake)
set_tests_properties(arm2_delay_bad_urdf_leaves_nothing PROPERTIES DEPENDS arm2_delay_bad_urdf_zero_mass)

# The same path through arm3_coupled's key, for two of the defects.
foreach(_case missing_inertial missing_parent)
  list(FIND _bad_urdf_cases ${_case} _i)
  math(EXPR _j "${_i} + 1")
  list(GET _bad_urdf_cases ${_j} _regex)
  fbsim_add_failure_test(arm3_coupled_bad_urdf_${_case} "arm3_coupled: error: .*${_regex}"
    $<TARGET_FILE:arm3_coupled> --t-end 1.5 --controller ac --quiet --set simulation.urdf=${FBSIM_BAD_URDF_DIR}/${_case}.urdf
    --out ${FBSIM_BAD_URDF_OUT}/arm3_${_case})
endforeach()
