# twin/security: roles and documents, the PKI and the security directory (no DDS), and secure
# participants over loopback DDS.
perch_add_test(security_policy_test SOURCES security_policy_test.cpp LIBS perch_security perch_px4_bridge TIMEOUT 30)
perch_add_test(security_store_test SOURCES security_store_test.cpp LIBS perch_security TIMEOUT 60)
perch_add_test(dds_security_test SOURCES dds_security_test.cpp LIBS perch_dds perch_app TIMEOUT 120)
perch_add_test(secure_flight_test SOURCES secure_flight_test.cpp LIBS perch_security perch_app TIMEOUT 300)
add_dependencies(secure_flight_test perch)
# A real-time flight through the bridge: alone, as the other real-time PX4 tests.
set_tests_properties(secure_flight_test PROPERTIES RUN_SERIAL TRUE)
add_test(NAME perch_security_check_missing_dir COMMAND perch security check /nonexistent_perch_keys)
set_tests_properties(perch_security_check_missing_dir PROPERTIES PASS_REGULAR_EXPRESSION "nonexistent_perch_keys")
