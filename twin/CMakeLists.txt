# The `perch` executable: its main plus every `*_command.cpp` of the source tree (each registers
# itself, see command_registry.h). Participants' DDS glue lives here in twin/ and beside each
# participant's folder; algorithm libraries stay DDS-free.
file(GLOB PERCH_COMMAND_SOURCES CONFIGURE_DEPENDS
     ${PERCH_SOURCE_DIR}/physics/*_command.cpp ${PERCH_SOURCE_DIR}/control/*_command.cpp
     ${PERCH_SOURCE_DIR}/policy/*_command.cpp ${PERCH_SOURCE_DIR}/training/*_command.cpp
     ${PERCH_SOURCE_DIR}/twin/*_command.cpp ${PERCH_SOURCE_DIR}/viewer/*_command.cpp)

add_executable(perch perch_main.cpp ${PERCH_COMMAND_SOURCES})
target_include_directories(perch PRIVATE ${PERCH_SOURCE_DIR})
target_compile_definitions(perch PRIVATE PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
target_link_libraries(perch PRIVATE CLI11::CLI11 perch_physics perch_viewer)
target_link_libraries(perch PRIVATE perch_training)  # perch train, perch eval

# DDS glue shared by every participant (twin/dds_*, episode streaming): RAII entities, ROS 2
# names, QoS profiles, WaitSet shutdown. Only participants and tests link it, never an algorithm.
add_library(perch_dds STATIC
  dds_names.cpp
  dds_participant.cpp
  dds_convert.cpp
  dds_waiter.cpp
  episode_stream.cpp
  policy_weights_message.cpp
)
target_include_directories(perch_dds PUBLIC ${PERCH_SOURCE_DIR})
target_compile_definitions(perch_dds PUBLIC PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
target_link_libraries(perch_dds PUBLIC perch_idl perch_control perch_policy spdlog::spdlog Threads::Threads)

# The participants (twin, control, policy): DDS glue around the algorithm libraries.
add_library(perch_participants STATIC
  child_process.cpp
  control_participant.cpp
  twin_participant.cpp
  policy_participant.cpp
  landing_task_episode.cpp
)
target_link_libraries(perch_participants PUBLIC perch_dds perch_physics perch_control perch_training)
target_link_libraries(perch PRIVATE perch_participants)

# The DDS trainer (`perch train-dds`, dds_train.h): episode stream → replay rows → TD3 updates →
# weights on rt/perch/policy_weights. DDS glue around perch_training, which stays DDS-free.
add_library(perch_dds_train STATIC
  dds_episode_source.cpp
  dds_train.cpp
)
target_link_libraries(perch_dds_train PUBLIC perch_dds perch_training)
target_link_libraries(perch PRIVATE perch_dds_train)

# The real-drone bridge (`perch px4-bridge`, docs/px4.md): the frame math is DDS-free
# (perch_px4_frames, Eigen only); the bridge is DDS glue over it and PX4's types (idl/px4/).
add_library(perch_px4_frames STATIC px4_frames.cpp)
target_include_directories(perch_px4_frames PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_frames PUBLIC Eigen3::Eigen)
add_library(perch_px4_bridge STATIC px4_bridge.cpp)
target_link_libraries(perch_px4_bridge PUBLIC perch_dds perch_px4_frames)
target_link_libraries(perch PRIVATE perch_px4_bridge)
