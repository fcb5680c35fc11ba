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
find_package(GTest REQUIRED)

# Warnings for the project's own targets only (third-party headers are SYSTEM).
function(fbsim_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  # GCC 12 reports -Wrestrict inside libstdc++ for plain std::string concatenation at -O2
  # (GCC bug 105329, a false positive); keep it from failing -Werror builds.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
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

set(FBSIM_ASSETS_DIR "${CMAKE_SOURCE_DIR}/assets")
set(FBSIM_SCRIPTS_DIR "${CMAKE_SOURCE_DIR}/scripts")

# Before the subdirectories: scenarios register their smoke tests with add_test.
enable_testing()
add_subdirectory(control)
add_subdirectory(engine)
add_subdirectory(scenarios)
add_subdirectory(tests)
# Fuzz targets: libFuzzer binaries with FBSIM_FUZZ=ON, else regression tests run by ctest.
add_subdirectory(fuzz)
if(FBSIM_BENCH)
  add_subdirectory(bench)
endif()
