# perch_training: the goal-conditioned landing task, replay buffers, HER, demonstrations, the
# training loop and the landing benchmark. Plain library: no DDS (design.md §1).
add_library(perch_training STATIC
  hindsight_relabel.cpp
  landing_goal.cpp
  replay_buffer.cpp
  training_config.cpp
)
target_include_directories(perch_training PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_training
  PUBLIC perch_physics Eigen3::Eigen Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus)
