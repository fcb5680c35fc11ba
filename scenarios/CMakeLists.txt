# scenarios/common: the shared runner (config, outputs, progress, lockstep loop glue).
file(GLOB FBSIM_SCENARIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(fbsim_scenario STATIC ${FBSIM_SCENARIO_SOURCES})
target_include_directories(fbsim_scenario PUBLIC ${CMAKE_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(fbsim_scenario PUBLIC fbsim_engine fbsim_render fbsim_control fbsim_parsers CLI11::CLI11 Threads::Threads)
target_compile_definitions(fbsim_scenario PUBLIC FBSIM_SCRIPTS_DIR="${FBSIM_SCRIPTS_DIR}")
fbsim_target_warnings(fbsim_scenario)

# One folder per scenario binary, each with its own CMakeLists.txt.
file(GLOB FBSIM_SCENARIO_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${FBSIM_SCENARIO_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
