# perch_physics: airframes, rotor/drag model, the Bullet twin with the inclined camera, the landing
# judge and dynamics randomization. No DDS (design.md §1).
add_library(perch_physics STATIC
  airframe.cpp
  data_dir.cpp
  bullet_world.cpp
  drag_model.cpp
  drop_scenario.cpp
  dynamics_params.cpp
  landing_judge.cpp
  observation_model.cpp
  rotor_model.cpp
  scene.cpp
  twin.cpp
)
target_include_directories(perch_physics PUBLIC ${PERCH_SOURCE_DIR})
target_compile_definitions(perch_physics PUBLIC PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
target_link_libraries(perch_physics PUBLIC Eigen3::Eigen PkgConfig::BULLET PRIVATE tomlplusplus::tomlplusplus)
# GCC 12 warns "__Y may be used uninitialized" inside avx512fintrin.h for Eigen code compiled
# with -march=native: a false positive (GCC bug 105593), silenced here only.
target_compile_options(perch_physics PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
