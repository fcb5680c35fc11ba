include(GoogleTest)

# One test executable per tests/test_*.cpp, linked against every project library.
function(fbsim_add_test source)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  get_property(scenario_libs GLOBAL PROPERTY FBSIM_SCENARIO_LIBRARIES)
  target_link_libraries(${name} PRIVATE ${scenario_libs} fbsim_scenario fbsim_engine fbsim_render fbsim_control fbsim_parsers fbsim_model GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FBSIM_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  fbsim_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
endfunction()

file(GLOB FBSIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${FBSIM_TEST_SOURCES})
  fbsim_add_test(${source})
endforeach()

# Scenario binaries refusing malformed URDFs with a clear message and a non-zero exit.
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_failure_tests.cmake)

# The one config mechanism: `--print-config` fed back as `--config` reproduces the run byte
# for byte (tests/print_config_roundtrip.cmake), for every scenario, each with settings
# that differ from the defaults (so a key the writer drops or the reader ignores shows).
set(FBSIM_ROUNDTRIP_OUT ${CMAKE_CURRENT_BINARY_DIR}/print_config_roundtrip)
add_test(NAME stewart_print_config_roundtrip COMMAND ${CMAKE_COMMAND} -DFBSIM_BIN=$<TARGET_FILE:stewart>
  "-DFBSIM_ARGS=--t-end;0.02;--gain-set;scaled;--run;tcac;--set;tcac.L_P1=2e5;--set;tcac.adaptation.phi_lo=[1010,63,32];--set;model_check.t_end=0.05;--set;model_check.settle_time=0.01;--set;solver_rows=bullet"
  -DFBSIM_QUIET=--quiet -DFBSIM_WORK=${FBSIM_ROUNDTRIP_OUT}/stewart -P ${CMAKE_CURRENT_SOURCE_DIR}/print_config_roundtrip.cmake)
add_test(NAME arm3_coupled_print_config_roundtrip COMMAND ${CMAKE_COMMAND} -DFBSIM_BIN=$<TARGET_FILE:arm3_coupled>
  "-DFBSIM_ARGS=--t-end;0.3;--controller;nnac;--set;evaluation.t_start=0.1;--set;controller.k1=7;--set;rbf.nodes=5"
  -DFBSIM_QUIET=--quiet -DFBSIM_WORK=${FBSIM_ROUNDTRIP_OUT}/arm3_coupled -P ${CMAKE_CURRENT_SOURCE_DIR}/print_config_roundtrip.cmake)
add_test(NAME arm2_delay_print_config_roundtrip COMMAND ${CMAKE_COMMAND} -DFBSIM_BIN=$<TARGET_FILE:arm2_delay>
  "-DFBSIM_ARGS=--t-end;0.1;--case;h0.5_X02;--set;controller.gamma0=12;--set;controller.lambda=80"
  -DFBSIM_WORK=${FBSIM_ROUNDTRIP_OUT}/arm2_delay -P ${CMAKE_CURRENT_SOURCE_DIR}/print_config_roundtrip.cmake)
add_test(NAME parallel_robot_print_config_roundtrip COMMAND ${CMAKE_COMMAND} -DFBSIM_BIN=$<TARGET_FILE:parallel_robot>
  "-DFBSIM_ARGS=--t-end;0.05;--robot;stewart_lebret36;--set;gains.omega_n=15;--set;reference.amplitude=[0.01];--set;csv_stride=3"
  -DFBSIM_QUIET=--quiet -DFBSIM_WORK=${FBSIM_ROUNDTRIP_OUT}/parallel_robot -P ${CMAKE_CURRENT_SOURCE_DIR}/print_config_roundtrip.cmake)
