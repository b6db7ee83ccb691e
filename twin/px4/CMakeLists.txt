# The real-drone bridge (`perch px4-bridge`, docs/px4.md): the frame math is DDS-free
# (perch_px4_frames, Eigen only); the bridge is DDS glue over it and PX4's types (idl/px4/).
add_library(perch_px4_frames STATIC px4_frames.cpp)
target_include_directories(perch_px4_frames PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_px4_frames PUBLIC Eigen3::Eigen)
add_library(perch_px4_bridge STATIC px4_bridge.cpp)
target_link_libraries(perch_px4_bridge PUBLIC perch_dds perch_px4_frames)
