# libFuzzer targets (issue 19, docs/reliability.md "Fuzzing"): every reader of user-edited files
# and of samples from the DDS domain. Built only by .ci/fuzz (PERCH_BUILD_FUZZERS, clang, the
# whole tree compiled with -fsanitize=address,undefined,fuzzer-no-link); each target links
# libFuzzer's main.
function(perch_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PERCH_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_definitions(${name} PRIVATE PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

perch_add_fuzzer(fuzz_weight_file LIBS perch_policy)
perch_add_fuzzer(fuzz_airframe LIBS perch_physics)
perch_add_fuzzer(fuzz_controller_gains LIBS perch_control)
perch_add_fuzzer(fuzz_training_config LIBS perch_training)
perch_add_fuzzer(fuzz_launch_file LIBS perch_app)
perch_add_fuzzer(fuzz_episode_json LIBS perch_viewer)
perch_add_fuzzer(fuzz_dds_messages LIBS perch_dds perch_participants perch_px4_frames perch_px4_bridge)

# The seed corpus of the targets whose inputs are not files in the tree.
add_executable(make_fuzz_corpus make_fuzz_corpus.cpp)
target_link_libraries(make_fuzz_corpus PRIVATE perch_dds perch_viewer)
target_compile_definitions(make_fuzz_corpus PRIVATE PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
