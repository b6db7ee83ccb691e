# tests for physics (budget: 60 s together)
perch_add_test(rotor_model_test SOURCES rotor_model_test.cpp LIBS perch_physics TIMEOUT 60)
