# tests for twin: DDS names, episode streaming, participants across processes (budget ≤ 120 s).
perch_add_test(dds_names_test SOURCES dds_names_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(episode_stream_test SOURCES episode_stream_test.cpp LIBS perch_dds TIMEOUT 60)
perch_add_test(twin_participant_test SOURCES twin_participant_test.cpp LIBS perch_participants TIMEOUT 120)
add_dependencies(twin_participant_test perch)
perch_add_test(realtime_watchdog_test SOURCES realtime_watchdog_test.cpp LIBS perch_participants TIMEOUT 90)
add_dependencies(realtime_watchdog_test perch)
perch_add_test(launch_command_test SOURCES launch_command_test.cpp LIBS perch_participants TIMEOUT 90)
add_dependencies(launch_command_test perch)
