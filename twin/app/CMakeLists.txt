# The `perch` executable: main, the command table and every subcommand (`*_command.cpp`), plus
# perch_app (child processes, launch files: launch_spec.h), which the launch tests and the DDS benchmark use too.
add_library(perch_app STATIC child_process.cpp launch_spec.cpp)
target_include_directories(perch_app PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_app PUBLIC perch_dds PRIVATE tomlplusplus::tomlplusplus)

file(GLOB PERCH_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(perch perch_main.cpp participant_options.cpp ${PERCH_COMMAND_SOURCES})
# build/perch, beside nothing else: the README's and CI's commands run it from there.
set_target_properties(perch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(perch PRIVATE ${PERCH_SOURCE_DIR})
target_link_libraries(perch PRIVATE CLI11::CLI11 perch_app perch_participants perch_dds_trainer perch_px4_bridge perch_px4_sim
                                    perch_viewer perch_reference perch_training perch_physics)
