# DDS glue shared by every participant: RAII entities, ROS 2 names, QoS profiles, WaitSet
# shutdown, message <-> struct conversions and checks, episode streaming, weight messages.
add_library(perch_dds STATIC
  dds_convert.cpp
  dds_discovery.cpp
  dds_names.cpp
  dds_participant.cpp
  dds_waiter.cpp
  episode_stream.cpp
  policy_weights_message.cpp
  trainer_demand_message.cpp
)
target_include_directories(perch_dds PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_dds PUBLIC perch_idl perch_security perch_training spdlog::spdlog Threads::Threads)
