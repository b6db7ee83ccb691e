# tests for training
perch_add_test(landing_goal_test SOURCES landing_goal_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(replay_buffer_test SOURCES replay_buffer_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(hindsight_relabel_test SOURCES hindsight_relabel_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(training_config_test SOURCES training_config_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(trainer_test SOURCES trainer_test.cpp LIBS perch_training TIMEOUT 120)
perch_add_test(landing_task_test SOURCES landing_task_test.cpp LIBS perch_training TIMEOUT 60)
perch_add_test(batch_assembly_test SOURCES batch_assembly_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(rollout_test SOURCES rollout_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(td3_test SOURCES td3_test.cpp LIBS perch_training TIMEOUT 120 LABELS training)
target_compile_options(td3_test PRIVATE -Wno-maybe-uninitialized)  # GCC bug 105593
perch_add_test(landing_rules_test SOURCES landing_rules_test.cpp LIBS perch_training TIMEOUT 30)
