# twin/dds: the participant, names, weight messages, episode streaming.
perch_add_test(dds_names_test SOURCES dds_names_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(policy_weights_message_test SOURCES policy_weights_message_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(trainer_demand_message_test SOURCES trainer_demand_message_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(episode_stream_test SOURCES episode_stream_test.cpp LIBS perch_dds TIMEOUT 60)
perch_add_test(dds_discovery_test SOURCES dds_discovery_test.cpp LIBS perch_dds TIMEOUT 30)
perch_add_test(dds_participant_test SOURCES dds_participant_test.cpp LIBS perch_dds TIMEOUT 60)
