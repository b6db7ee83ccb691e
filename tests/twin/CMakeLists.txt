# tests for twin: DDS names, episode streaming, participants across processes (budget ≤ 120 s).
perch_add_test(dds_names_test SOURCES dds_names_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(policy_weights_message_test SOURCES policy_weights_message_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(episode_stream_test SOURCES episode_stream_test.cpp LIBS perch_dds TIMEOUT 60)
perch_add_test(twin_participant_test SOURCES twin_participant_test.cpp LIBS perch_participants TIMEOUT 120)
add_dependencies(twin_participant_test perch)
perch_add_test(realtime_watchdog_test SOURCES realtime_watchdog_test.cpp LIBS perch_participants TIMEOUT 90)
add_dependencies(realtime_watchdog_test perch)
# Wall-clock watchdog: run alone, so a neighbouring multi-process test cannot starve its processes.
set_tests_properties(realtime_watchdog_test PROPERTIES RUN_SERIAL TRUE)
perch_add_test(launch_command_test SOURCES launch_command_test.cpp LIBS perch_participants TIMEOUT 90)
add_dependencies(launch_command_test perch)
# The policy participant: a benchmark episode over DDS (twin + control + policy) equals the in-process
# one; weights over DDS checked by version, architecture and checksum.
perch_add_test(policy_participant_test SOURCES policy_participant_test.cpp LIBS perch_participants TIMEOUT 120)
perch_add_test(landing_task_episode_test SOURCES landing_task_episode_test.cpp LIBS perch_participants TIMEOUT 30)
add_dependencies(policy_participant_test perch)

# `perch demo` (the README's main job) end to end: the shipped policy flies its default approach,
# the judge's verdict is printed and the episode file and both pictures are written. The outcome
# itself is the policy's business (docs/results.md); the test checks the wiring.
add_test(NAME perch_demo_smoke
         COMMAND ${CMAKE_COMMAND} -E env
                 sh -c "rm -rf demo_smoke && $<TARGET_FILE:perch> demo --out demo_smoke && test -s demo_smoke/episode.json && test -s demo_smoke/touchdown.png && test -s demo_smoke/filmstrip.png")
set_tests_properties(perch_demo_smoke PROPERTIES TIMEOUT 60)
add_test(NAME perch_demo_bad_angle COMMAND perch demo --angle 2.0 --no-render --out demo_bad)
set_tests_properties(perch_demo_bad_angle PROPERTIES PASS_REGULAR_EXPRESSION "--angle must be in \\[0, pi/2\\) rad, got 2")
# The DDS trainer: episode source unit tests, and two twin sets → trainer → weights end to end.
perch_add_test(dds_train_test SOURCES dds_train_test.cpp LIBS perch_dds_train perch_participants TIMEOUT 60)
add_dependencies(dds_train_test perch)
# The real-drone bridge: frame conversions (no DDS), and `perch px4-bridge` against a fake PX4.
perch_add_test(px4_frames_test SOURCES px4_frames_test.cpp LIBS perch_px4_frames TIMEOUT 30)
perch_add_test(px4_bridge_test SOURCES px4_bridge_test.cpp LIBS perch_px4_bridge perch_participants TIMEOUT 60)
add_dependencies(px4_bridge_test perch)
add_test(NAME perch_px4_bridge_bad_timeout COMMAND perch px4-bridge --setpoint-timeout -1)
set_tests_properties(perch_px4_bridge_bad_timeout PROPERTIES
                     PASS_REGULAR_EXPRESSION "--setpoint-timeout must be in \\(0, 5\\] s, got -1")
add_test(NAME perch_px4_bridge_bad_px4_ns COMMAND perch px4-bridge --px4-ns UAV-1)
set_tests_properties(perch_px4_bridge_bad_px4_ns PROPERTIES PASS_REGULAR_EXPRESSION "namespace 'UAV-1'")
add_test(NAME perch_px4_bridge_bad_origin COMMAND perch px4-bridge --origin-enu 0,nan,0)
set_tests_properties(perch_px4_bridge_bad_origin PROPERTIES PASS_REGULAR_EXPRESSION "origin must be finite")
