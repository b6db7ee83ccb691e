# The real-drone bridge (`perch px4-bridge`, docs/px4.md): the frame math is DDS-free
# (perch_px4_frames, Eigen only); the bridge is DDS glue over it and PX4's types (idl/px4/).
add_library(perch_px4_frames STATIC px4_frames.cpp)
target_include_directories(perch_px4_frames PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_frames PUBLIC Eigen3::Eigen)
# Both sides of PX4's offboard interface, DDS-free: the vehicle behind `perch px4-sim` (PX4's
# commander rules, the twin flown by PX4's controller cascade, control/px4_controller.h) and the
# bridge's offboard session (episodes, heading alignment, heartbeat rules, the perch commit).
add_library(perch_px4_vehicle STATIC px4_commander.cpp px4_vehicle.cpp px4_offboard_session.cpp)
target_include_directories(perch_px4_vehicle PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_vehicle PUBLIC perch_px4_frames perch_training perch_control perch_physics)
add_library(perch_px4_bridge STATIC px4_bridge.cpp px4_message_versions.cpp)
target_link_libraries(perch_px4_bridge PUBLIC perch_dds perch_px4_vehicle perch_training)
# `perch px4-sim`: the DDS side of the PX4-interface vehicle.
add_library(perch_px4_sim STATIC px4_sim.cpp)
target_link_libraries(perch_px4_sim PUBLIC perch_px4_bridge perch_px4_vehicle perch_training)
