# perch_add_test(<name> SOURCES <files...> LIBS <targets...> [TIMEOUT <s>] [LABELS <labels...>])
# One CMake line per test file, as in Drake: the test target is named after the file.
function(perch_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}"
                                             PERCH_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Sanitizer builds run several times slower (.ci/sanitize sets the scale).
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${PERCH_TEST_TIMEOUT_SCALE}")
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# perch_add_benchmark(<name> SOURCES <files...> LIBS <targets...>): a program, never a test.
function(perch_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  if(PERCH_BUILD_BENCHMARKS)
    add_executable(${name} ${B_SOURCES})
    target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark benchmark::benchmark_main)
    target_compile_definitions(${name} PRIVATE PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
  endif()
endfunction()
