# tests for training
perch_add_test(landing_goal_test SOURCES landing_goal_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(replay_buffer_test SOURCES replay_buffer_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(hindsight_relabel_test SOURCES hindsight_relabel_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(training_config_test SOURCES training_config_test.cpp LIBS perch_training TIMEOUT 30)
perch_add_test(trainer_test SOURCES trainer_test.cpp LIBS perch_training TIMEOUT 120)
perch_add_test(landing_task_test SOURCES landing_task_test.cpp LIBS perch_training TIMEOUT 60)
perch_add_test(train_eval_cli_test SOURCES train_eval_cli_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(train_eval_cli_test perch)
