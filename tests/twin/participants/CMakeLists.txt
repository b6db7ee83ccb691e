# twin/participants: the twin, control and policy participants across processes.
perch_add_test(safe_state_watchdog_test SOURCES safe_state_watchdog_test.cpp LIBS perch_participants TIMEOUT 30)
perch_add_test(setpoint_guard_test SOURCES setpoint_guard_test.cpp LIBS perch_participants TIMEOUT 30)
perch_add_test(state_answering_test SOURCES state_answering_test.cpp LIBS perch_participants TIMEOUT 30)
perch_add_test(twin_participant_test SOURCES twin_participant_test.cpp LIBS perch_participants perch_app TIMEOUT 120)
add_dependencies(twin_participant_test perch)
perch_add_test(control_participant_test SOURCES control_participant_test.cpp LIBS perch_participants perch_app TIMEOUT 120)
add_dependencies(control_participant_test perch)
perch_add_test(realtime_watchdog_test SOURCES realtime_watchdog_test.cpp LIBS perch_participants perch_app TIMEOUT 90)
add_dependencies(realtime_watchdog_test perch)
# Wall-clock watchdog: run alone, so a neighbouring multi-process test cannot starve its processes.
set_tests_properties(realtime_watchdog_test control_participant_test PROPERTIES RUN_SERIAL TRUE)
# The policy participant: a benchmark episode over DDS (twin + control + policy) equals the in-process
# one; weights over DDS checked by version, architecture and checksum.
perch_add_test(policy_participant_test SOURCES policy_participant_test.cpp LIBS perch_participants perch_app TIMEOUT 120)
add_dependencies(policy_participant_test perch)
perch_add_test(twin_episode_stream_test SOURCES twin_episode_stream_test.cpp LIBS perch_participants TIMEOUT 60)
