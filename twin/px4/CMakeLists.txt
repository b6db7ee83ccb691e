# The real-drone bridge (`perch px4-bridge`, docs/px4.md): the frame math is DDS-free
# (perch_px4_frames, Eigen only); the bridge is DDS glue over it and PX4's types (idl/px4/).
add_library(perch_px4_frames STATIC px4_frames.cpp)
target_include_directories(perch_px4_frames PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_frames PUBLIC Eigen3::Eigen)
# The vehicle behind `perch px4-sim`, DDS-free: PX4's commander rules and the twin flown by PX4's
# controller cascade (control/px4_controller.h).
add_library(perch_px4_vehicle STATIC px4_commander.cpp px4_vehicle.cpp)
target_include_directories(perch_px4_vehicle PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_vehicle PUBLIC perch_control perch_physics)
# The bridge's offboard session, DDS-free: episodes, heading alignment, heartbeat rules, the commit.
add_library(perch_px4_session STATIC px4_offboard_session.cpp px4_message_versions.cpp)
target_include_directories(perch_px4_session PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_session PUBLIC perch_px4_frames perch_training perch_control)
add_library(perch_px4_bridge STATIC px4_bridge.cpp px4_odometry_message.cpp)
target_link_libraries(perch_px4_bridge PUBLIC perch_dds perch_px4_session perch_training)
# `perch px4-sim`: the DDS side of the PX4-interface vehicle.
add_library(perch_px4_sim STATIC px4_sim.cpp)
target_link_libraries(perch_px4_sim PUBLIC perch_px4_bridge perch_px4_vehicle perch_training)
