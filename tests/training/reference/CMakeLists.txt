# tests for training/reference
perch_add_test(pendulum_test SOURCES pendulum_test.cpp LIBS perch_reference TIMEOUT 30)
perch_add_test(lunar_lander_test SOURCES lunar_lander_test.cpp LIBS perch_reference TIMEOUT 60)
perch_add_test(lunar_goal_test SOURCES lunar_goal_test.cpp LIBS perch_reference TIMEOUT 60)
