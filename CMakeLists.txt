# perch — learning to land a quadcopter on an inclined surface.
# One library per top-level folder; one `perch` executable with subcommands.
cmake_minimum_required(VERSION 3.22)
project(perch VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PERCH_NATIVE "Compile for this machine's CPU (-march=native): AVX2/AVX-512 for the networks" ON)
option(PERCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PERCH_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" ON)
# libFuzzer targets (tests/fuzz): clang only, with -fsanitize=...,fuzzer-no-link on everything
# (.ci/fuzz configures it).
option(PERCH_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
set(PERCH_TEST_TIMEOUT_SCALE 1 CACHE STRING "Multiplies every test's timeout (sanitizer builds: .ci/sanitize)")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(PERCH_NATIVE)
  add_compile_options(-march=native)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PerchDependencies)
include(PerchHelpers)

# Where data files (airframes, gains, configs, models) live; compiled in as the default search root.
set(PERCH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(idl)
add_subdirectory(physics)
add_subdirectory(control)
add_subdirectory(policy)
add_subdirectory(training)
add_subdirectory(viewer)
add_subdirectory(twin)

if(PERCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PERCH_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# `cmake --install build --prefix DIR`: DIR/bin/perch and its data files under DIR/share/perch (the
# source tree's layout; physics/data_dir.h finds them from the executable), so it runs anywhere.
include(GNUInstallDirs)
install(TARGETS perch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(PERCH_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/perch)
install(DIRECTORY physics/airframes DESTINATION ${PERCH_DATA_INSTALL_DIR}/physics FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY control/gains DESTINATION ${PERCH_DATA_INSTALL_DIR}/control FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY training/configs DESTINATION ${PERCH_DATA_INSTALL_DIR}/training FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY policy/models DESTINATION ${PERCH_DATA_INSTALL_DIR}/policy)
install(FILES idl/qos_profiles.xml DESTINATION ${PERCH_DATA_INSTALL_DIR}/idl)
