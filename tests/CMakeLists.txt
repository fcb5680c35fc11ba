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
