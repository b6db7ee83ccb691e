# The participants (twin, control, policy): thin DDS glue around the algorithm libraries.
add_library(perch_participants STATIC
  control_participant.cpp
  episode_spec.cpp
  twin_episode_stream.cpp
  twin_log.cpp
  policy_participant.cpp
  safe_state_watchdog.cpp
  setpoint_guard.cpp
  trainer_demand_reader.cpp
  state_answering.cpp
  task_episode_rules.cpp
  twin_participant.cpp
  twin_participant_options.cpp
  twin_state_publisher.cpp
)
target_link_libraries(perch_participants PUBLIC perch_dds perch_physics perch_control perch_training)
