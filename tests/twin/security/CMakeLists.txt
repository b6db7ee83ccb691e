# twin/security: roles and documents, the PKI and the security directory (no DDS), and secure
# participants over loopback DDS.
perch_add_test(security_policy_test SOURCES security_policy_test.cpp LIBS perch_security perch_px4_bridge TIMEOUT 30)
perch_add_test(security_store_test SOURCES security_store_test.cpp LIBS perch_security TIMEOUT 60)
perch_add_test(dds_security_test SOURCES dds_security_test.cpp LIBS perch_dds perch_app TIMEOUT 120)
