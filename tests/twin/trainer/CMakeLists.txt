# twin/trainer: episode source unit tests, and two twin sets → trainer → weights end to end;
# a learning episode over DDS against the in-process rollout, row by row.
perch_add_test(dds_train_test SOURCES dds_train_test.cpp LIBS perch_dds_trainer perch_participants perch_app TIMEOUT 60)
add_dependencies(dds_train_test perch)
perch_add_test(dds_episode_source_test SOURCES dds_episode_source_test.cpp LIBS perch_dds_trainer perch_participants perch_app TIMEOUT 120)
add_dependencies(dds_episode_source_test perch)
