# twin/px4: frame conversions (no DDS), and `perch px4-bridge` against a fake PX4.
perch_add_test(px4_frames_test SOURCES px4_frames_test.cpp LIBS perch_px4_frames TIMEOUT 30)
perch_add_test(px4_bridge_test SOURCES px4_bridge_test.cpp LIBS perch_px4_bridge perch_participants perch_app TIMEOUT 60)
add_dependencies(px4_bridge_test perch)
add_test(NAME perch_px4_bridge_bad_timeout COMMAND perch px4-bridge --setpoint-timeout -1)
set_tests_properties(perch_px4_bridge_bad_timeout PROPERTIES
                     PASS_REGULAR_EXPRESSION "--setpoint-timeout must be in \\(0, 5\\] s, got -1")
add_test(NAME perch_px4_bridge_bad_px4_ns COMMAND perch px4-bridge --px4-ns UAV-1)
set_tests_properties(perch_px4_bridge_bad_px4_ns PROPERTIES PASS_REGULAR_EXPRESSION "namespace 'UAV-1'")
add_test(NAME perch_px4_bridge_bad_origin COMMAND perch px4-bridge --origin-enu 0,nan,0)
set_tests_properties(perch_px4_bridge_bad_origin PROPERTIES PASS_REGULAR_EXPRESSION "origin must be finite")
perch_add_test(px4_commander_test SOURCES px4_commander_test.cpp LIBS perch_px4_vehicle TIMEOUT 30)
perch_add_test(px4_vehicle_test SOURCES px4_vehicle_test.cpp LIBS perch_px4_vehicle TIMEOUT 60)
