# perch_reference: the RL reference suite's standard environments (Pendulum-v1,
# LunarLanderContinuous on Box2D) behind the same GoalEnv as the landing task, so the learner is
# checked against published numbers (docs/rl-reference.md). Plain library: no DDS.
add_library(perch_reference STATIC
  lunar_goal.cpp
  lunar_lander.cpp
  pendulum.cpp
  reference_envs.cpp
)
target_include_directories(perch_reference PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_reference PUBLIC perch_training PRIVATE box2d::box2d)
