cmake_minimum_required(VERSION 3.25)
project(fbsim VERSION 0.1.0 LANGUAGES CXX)

# fbsim: published robot controllers run against Bullet's Featherstone engine.
# Layout and rules: docs/architecture.md. control/ never links Bullet.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FBSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FBSIM_BENCH "Build the benchmarks in bench/" ON)
option(FBSIM_WERROR "Treat warnings in the project's own code as errors" ON)
option(FBSIM_FUZZ "Build the libFuzzer targets in fuzz/ (clang, -fsanitize=fuzzer,address,undefined; scripts/fuzz.sh)" OFF)

if(FBSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FBSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FBSIM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer and the sanitizers in every project target; only fuzz/ links the fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(sdformat12 REQUIRED)
find_package(GTest REQUIRED)

# Warnings for the project's own targets only (third-party headers are SYSTEM).
function(fbsim_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  # GCC 12 reports -Wrestrict inside libstdc++ for plain std::string concatenation at -O2
  # (GCC bug 105329, a false positive); keep it from failing -Werror builds.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  # With ASan/UBSan, GCC 12 reports -Wmaybe-uninitialized inside libstdc++ (std::regex's
  # std::function moves, pulled in by sdformat's headers in engine/sdf_model.cpp): the
  # instrumentation defeats the analysis (GCC's manual warns of such false positives). The
  # normal build keeps the warning.
  if(FBSIM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(FBSIM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# add_test that passes when the command fails (non-zero exit) with output matching REGEX.
function(fbsim_add_failure_test name regex)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DFBSIM_COMMAND=${ARGN}" "-DFBSIM_REGEX=${regex}"
           -P ${CMAKE_SOURCE_DIR}/cmake/expect_failure.cmake)
endfunction()

# A scenario: its run library (linked by the tests too) and its binary.
#   fbsim_add_scenario(NAME LIBRARY lib SOURCES run.cpp ...)
function(fbsim_add_scenario name)
  cmake_parse_arguments(S "" "LIBRARY" "SOURCES" ${ARGN})
  add_library(${S_LIBRARY} STATIC ${S_SOURCES})
  target_link_libraries(${S_LIBRARY} PUBLIC fbsim_scenario)
  target_compile_definitions(${S_LIBRARY} PUBLIC FBSIM_ASSETS_DIR="${FBSIM_ASSETS_DIR}")
  fbsim_target_warnings(${S_LIBRARY})
  # Tests link every scenario library listed here.
  set_property(GLOBAL APPEND PROPERTY FBSIM_SCENARIO_LIBRARIES ${S_LIBRARY})
  add_executable(${name} main.cpp)
  target_link_libraries(${name} PRIVATE ${S_LIBRARY})
  fbsim_target_warnings(${name})
endfunction()

# Determinism: two runs of one config (the command's arguments after ARGS) write the same
# bytes in every file but timing.json, and at least MIN_FILES files.
#   fbsim_add_determinism_test(NAME binary WORK dir MIN_FILES n ARGS ...)
function(fbsim_add_determinism_test name)
  cmake_parse_arguments(D "" "WORK;MIN_FILES" "ARGS" ${ARGN})
  foreach(_run a b)
    add_test(NAME ${name}_determinism_${_run} COMMAND ${name} ${D_ARGS} --out ${D_WORK}/determinism_${_run})
    set_tests_properties(${name}_determinism_${_run} PROPERTIES FIXTURES_SETUP ${name}_determinism)
  endforeach()
  add_test(NAME ${name}_determinism COMMAND ${CMAKE_COMMAND} -DFBSIM_A=${D_WORK}/determinism_a
    -DFBSIM_B=${D_WORK}/determinism_b -DFBSIM_IGNORE=timing.json -DFBSIM_MIN_FILES=${D_MIN_FILES}
    -P ${CMAKE_SOURCE_DIR}/tests/compare_output_trees.cmake)
  set_tests_properties(${name}_determinism PROPERTIES FIXTURES_REQUIRED ${name}_determinism)
endfunction()

set(FBSIM_ASSETS_DIR "${CMAKE_SOURCE_DIR}/assets")
set(FBSIM_SCRIPTS_DIR "${CMAKE_SOURCE_DIR}/scripts")

# Before the subdirectories: scenarios register their smoke tests with add_test.
enable_testing()
add_subdirectory(control)
add_subdirectory(engine)
add_subdirectory(scenarios)
add_subdirectory(tools)
add_subdirectory(tests)
# Fuzz targets: libFuzzer binaries with FBSIM_FUZZ=ON, else regression tests run by ctest.
add_subdirectory(fuzz)
if(FBSIM_BENCH)
  add_subdirectory(bench)
endif()
