# Training past one machine (issue 18): hosts as network namespaces (netns.sh), discovery servers,
# a trainer and two twin sets started by `perch launch --host`, through packet loss and kills
# (cluster_test.sh says each case). Skipped (exit 77, saying why) without network namespaces. The
# script's own waits scale with PERCH_TEST_TIMEOUT_SCALE (sanitizer builds), as the timeout does.
math(EXPR PERCH_CLUSTER_TIMEOUT "600 * ${PERCH_TEST_TIMEOUT_SCALE}")
add_test(NAME cluster_test COMMAND env PERCH_TEST_TIMEOUT_SCALE=${PERCH_TEST_TIMEOUT_SCALE}
                                   bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.sh $<TARGET_FILE:perch>)
set_tests_properties(cluster_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${PERCH_CLUSTER_TIMEOUT} LABELS dds
                     PASS_REGULAR_EXPRESSION "cluster: every case passed")
