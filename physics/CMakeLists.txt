add_library(perch_physics STATIC
  airframe.cpp
)
target_include_directories(perch_physics PUBLIC ${PERCH_SOURCE_DIR})
target_compile_definitions(perch_physics PUBLIC PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
target_link_libraries(perch_physics PUBLIC Eigen3::Eigen PkgConfig::BULLET PRIVATE tomlplusplus::tomlplusplus)
