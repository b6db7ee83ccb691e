# perch_training: the goal-conditioned landing task, replay buffers, HER, demonstrations, the
# training loop and the landing benchmark. Plain library: no DDS (design.md §1).
add_library(perch_training STATIC
  batch_assembly.cpp
  checkpoint_selection.cpp
  hindsight_relabel.cpp
  incline_sampler.cpp
  landing_benchmark.cpp
  landing_goal.cpp
  landing_rules.cpp
  landing_task.cpp
  ppo.cpp
  ppo_trainer.cpp
  replay_buffer.cpp
  return_evaluation.cpp
  rollout.cpp
  run_directory.cpp
  td3.cpp
  trainer.cpp
  training_config.cpp
)
target_include_directories(perch_training PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_training
  PUBLIC perch_physics perch_control perch_policy Eigen3::Eigen Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

add_subdirectory(reference)
