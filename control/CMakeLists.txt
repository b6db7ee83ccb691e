# perch_control: the geometric PD controller (eq. 1.14–1.20), PX4's controller cascade (px4-sim), motor allocation (eq. 1.1 inverted),
# the §6.1.3 learning action, demonstrators, the closed-loop rollout, step responses and the twin's
# watchdog safe descent. No DDS (design.md §1).
add_library(perch_control STATIC
  closed_loop.cpp
  demonstrator.cpp
  perching_demonstrator.cpp
  geometric_controller.cpp
  motor_allocation.cpp
  policy_action.cpp
  px4_controller.cpp
  safe_descent.cpp
  step_response.cpp
)
target_include_directories(perch_control PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_control PUBLIC perch_physics Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus)
