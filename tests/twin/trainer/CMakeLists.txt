# twin/trainer: episode source unit tests, and two twin sets → trainer → weights end to end.
perch_add_test(dds_train_test SOURCES dds_train_test.cpp LIBS perch_dds_trainer perch_participants perch_app TIMEOUT 60)
add_dependencies(dds_train_test perch)
